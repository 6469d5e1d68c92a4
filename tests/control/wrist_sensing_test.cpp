// Wrist force/torque sensing on the real simulation: what the controller makes of its wrist sensors (the
// hands' weight and motion taken out) against what the contacts do to the object; the sensors' noise; the
// internal force feedback and the slip reflex built on them.

#include "coopmanip/control/wrist_sensing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "coopmanip/sim/closed_loop.hpp"
#include "io/scenario.hpp"
#include "support/reference_scene.hpp"

namespace {

using namespace coopmanip;

// Steps a scenario; calls `each` after every cycle with the loop's data.
void runCycles(const io::Scenario& scenario, double duration,
               const std::function<void(const sim::LoopModel&, const sim::LoopData&)>& each) {
  const sim::LoopModel model(scenario.loop);
  sim::LoopData data(model);
  data.setpoint = scenario.setpoint;
  sim::reset(model, data);
  const long cycles = std::lround(duration / model.control_period);
  for (long k = 0; k < cycles; ++k) {
    sim::cycle(model, data);
    each(model, data);
  }
}

// The sensed internal forces of each cycle against the contacts' of the cycle before (the sensors read the
// state the last step started from), after the first cooperative second.
struct SensingError {
  long cycles = 0;
  double tension_rms = 0.0, tension_max = 0.0, moment_rms = 0.0, moment_max = 0.0;
};

SensingError sensingError(const io::Scenario& scenario, double duration) {
  SensingError e;
  double sum = 0.0, moment_sum = 0.0;
  long coop = 0, moment_count = 0;
  sim::Sample last;
  bool have_last = false;
  runCycles(scenario, duration, [&](const sim::LoopModel&, const sim::LoopData& d) {
    const sim::Sample& s = d.sample;
    if (s.mode == control::Mode::kCooperative && ++coop > 1000 && have_last) {
      EXPECT_TRUE(d.output.sensed) << "t = " << s.t;
      for (int k = 0; k < s.tension_sensed.size(); ++k) {
        const double err = s.tension_sensed[k] - last.tension_meas[k];
        sum += err * err;
        e.tension_max = std::max(e.tension_max, std::abs(err));
      }
      for (int k = 0; k < s.moments_sensed.size(); ++k) {
        const double err = s.moments_sensed[k] - last.moments_meas[k];
        moment_sum += err * err;
        ++moment_count;
        e.moment_max = std::max(e.moment_max, std::abs(err));
      }
      ++e.cycles;
    }
    last = s;
    have_last = s.mode == control::Mode::kCooperative;
  });
  e.tension_rms = std::sqrt(sum / std::max(1L, e.cycles * last.tension_meas.size()));
  e.moment_rms = std::sqrt(moment_sum / std::max(1L, moment_count));
  std::printf(
      "sensed against the contacts: tension %.4f N RMS, %.3f N max; internal moments %.4f N m RMS, "
      "%.3f N m max\n",
      e.tension_rms, e.tension_max, e.moment_rms, e.moment_max);
  return e;
}

// Both grasps hold through welds (the friction grasp's sticking pads, the weld grasp's), whose rotational rows
// MuJoCo 2.2.2's sensors misread; the simulated wrist puts that right (docs/models.md). Without it the
// internal moments read 0.26 N m RMS off with the pads sticking.
TEST(WristSensing, ThePumasSensorsSeeTheInternalForcesTheGraspsMake) {
  for (const std::string grasp : {"friction", "weld"}) {
    const SensingError e =
        sensingError(test::referenceScenario({"controller.internal_forces=optimal", "grasp.type=" + grasp}), 2.5);
    EXPECT_GT(e.cycles, 1000) << grasp;
    EXPECT_LE(e.tension_rms, 0.02) << grasp << ": N";
    EXPECT_LE(e.tension_max, 0.1) << grasp << ": N";
    EXPECT_LE(e.moment_rms, 0.01) << grasp << ": N m";
    EXPECT_LE(e.moment_max, 0.05) << grasp << ": N m";
  }
}

TEST(WristSensing, ThePandasHeavierHandsAreWeighedToo) {
  const SensingError e =
      sensingError(io::loadScenario(test::sourcePath("scenarios/three_panda_table.yaml"), {}), 2.5);
  EXPECT_GT(e.cycles, 1000);
  EXPECT_LE(e.tension_rms, 0.02) << "N, three members";
  EXPECT_LE(e.moment_rms, 0.01) << "N m";
}

TEST(WristSensing, AnArmWithoutAWristSiteIsNotSensed) {
  bool any = false;
  runCycles(test::referenceScenario({"arms.robot1.wrist_site=none"}), 0.3,
            [&](const sim::LoopModel&, const sim::LoopData& d) {
              any = any || d.measurement.wrist_sensed || d.output.sensed;
            });
  EXPECT_FALSE(any);
}

// The noise: white, of the asked deviation, the same from the same seed and another from another. Without the
// feedback the controller's torques do not depend on it, so the noisy and the exact runs share one state.
TEST(WristSensing, TheNoiseIsWhiteOfTheAskedSizeAndRepeats) {
  const auto readings = [](const std::vector<std::string>& settings) {
    std::vector<double> out;
    runCycles(test::referenceScenario(settings), 0.5, [&](const sim::LoopModel&, const sim::LoopData& d) {
      for (int i = 0; i < 2; ++i) {
        const control::WristReading& r = d.measurement.wrist[i];
        out.insert(out.end(),
                   {r.force.x(), r.force.y(), r.force.z(), r.torque.x(), r.torque.y(), r.torque.z()});
      }
    });
    return out;
  };
  const std::vector<double> exact = readings({});
  const std::vector<double> noisy = readings({"sensors.ft_noise=[0.5, 0.05]"});
  const std::vector<double> again = readings({"sensors.ft_noise=[0.5, 0.05]"});
  const std::vector<double> other = readings({"sensors.ft_noise=[0.5, 0.05]", "sensors.seed=7"});
  ASSERT_EQ(exact.size(), noisy.size());
  EXPECT_EQ(noisy, again);
  EXPECT_NE(noisy, other);
  double force2 = 0.0, torque2 = 0.0, lag1 = 0.0;
  long n = 0;
  for (std::size_t k = 0; k < exact.size(); k += 6, ++n)
    for (int c = 0; c < 3; ++c) {
      const double ef = noisy[k + c] - exact[k + c];
      force2 += ef * ef;
      torque2 += std::pow(noisy[k + 3 + c] - exact[k + 3 + c], 2);
      if (k >= 12) lag1 += ef * (noisy[k - 12 + c] - exact[k - 12 + c]);  // the same arm's previous reading
    }
  const double force_std = std::sqrt(force2 / (3.0 * n)), torque_std = std::sqrt(torque2 / (3.0 * n));
  EXPECT_NEAR(force_std, 0.5, 0.05);
  EXPECT_NEAR(torque_std, 0.05, 0.005);
  EXPECT_LE(std::abs(lag1 / force2), 0.1) << "successive readings correlated";
}

// Internal force error statistics after the first cooperative second: the mean of measured - chosen for the
// tension and each internal moment.
struct InternalBias {
  double tension = 0.0;
  double moment_max = 0.0;
  double correction_max = 0.0;  // N, the largest tension correction the feedback made
  bool dropped = false;
};

InternalBias internalBias(const std::vector<std::string>& settings, double duration) {
  InternalBias b;
  long coop = 0, n = 0;
  std::vector<double> moments(5, 0.0);
  runCycles(test::referenceScenario(settings), duration, [&](const sim::LoopModel&, const sim::LoopData& d) {
    const sim::Sample& s = d.sample;
    if (s.mode == control::Mode::kSafe) b.dropped = true;
    if (s.mode != control::Mode::kCooperative) return;
    if (d.output.tension_correction.size() > 0)
      b.correction_max = std::max(b.correction_max, d.output.tension_correction.cwiseAbs().maxCoeff());
    if (++coop <= 1000) return;
    b.tension += s.tension_meas[0] - s.tension_cmd[0];
    for (int k = 0; k < 5; ++k) moments[k] += s.moments_meas[k] - s.moments_cmd[k];
    ++n;
  });
  b.tension /= static_cast<double>(n);
  for (double m : moments) b.moment_max = std::max(b.moment_max, std::abs(m / static_cast<double>(n)));
  return b;
}

TEST(InternalFeedback, RemovesTheInternalForceErrorOfAWrongArmModel) {
  const std::vector<std::string> lighter = {"controller.internal_forces=optimal", "errors.arm_mass=[0.85, 1]",
                                            "controller.internal_feedback=false"};
  std::vector<std::string> with = lighter;
  with.back() = "controller.internal_feedback=true";
  const InternalBias open = internalBias(lighter, 4.0);
  const InternalBias closed = internalBias(with, 4.0);
  EXPECT_FALSE(open.dropped);
  EXPECT_FALSE(closed.dropped);
  EXPECT_GE(std::abs(open.tension), 0.1) << "the lighter arm squeezes the box off its setpoint";
  EXPECT_GE(open.moment_max, 0.1);
  EXPECT_LE(std::abs(closed.tension), 0.05) << "N, mean after the first second";
  EXPECT_LE(closed.moment_max, 0.02) << "N m";
  EXPECT_EQ(open.correction_max, 0.0);
  EXPECT_GT(closed.correction_max, 0.05);
}

TEST(InternalFeedback, ItsCorrectionStaysWithinItsBound) {
  const InternalBias b =
      internalBias({"controller.internal_forces=optimal", "errors.arm_mass=[0.8, 1]",
                    "controller.internal_feedback=true", "controller.feedback_force_limit=0.1"},
                   3.0);
  EXPECT_FALSE(b.dropped);
  EXPECT_LE(b.correction_max, 0.1 + 1e-12);
  EXPECT_GE(b.correction_max, 0.1 - 1e-9) << "the bound is reached: the arm's error is larger";
  EXPECT_GE(std::abs(b.tension), 0.05) << "so some error is left";
}

TEST(InternalFeedback, WithoutModelErrorsItChangesLittle) {
  const InternalBias open = internalBias({"controller.internal_forces=optimal"}, 3.0);
  const InternalBias closed =
      internalBias({"controller.internal_forces=optimal", "controller.internal_feedback=true"}, 3.0);
  EXPECT_FALSE(closed.dropped);
  EXPECT_LE(std::abs(open.tension), 0.05);
  EXPECT_LE(std::abs(closed.tension), 0.05);
  EXPECT_LE(closed.moment_max, 0.02);
}

// The slip reflex: the fixed -15 N with a 15 N grip runs at 0.95 of the friction cone; past the 0.7 margin
// the reflex grips harder until the sensed friction use is back at the margin.
TEST(InternalFeedback, TheSlipReflexGripsHarderUntilTheFrictionUseIsAtTheMargin) {
  double grip_max = 0.0, use_max = 0.0, grip_min = 1e9;
  long coop = 0;
  runCycles(test::referenceScenario({"controller.internal_feedback=true"}), 3.0,
            [&](const sim::LoopModel& model, const sim::LoopData& d) {
              const sim::Sample& s = d.sample;
              ASSERT_NE(s.mode, control::Mode::kSafe);
              if (s.mode != control::Mode::kCooperative || ++coop <= 1000) return;
              for (int i = 0; i < 2; ++i) {
                grip_max = std::max(grip_max, s.grip[i]);
                grip_min = std::min(grip_min, s.grip[i]);
                use_max = std::max(use_max, s.grasp[i].friction_use);
                EXPECT_LE(s.grip[i], d.controller.contacts[i].grip_max);
              }
              (void)model;
            });
  EXPECT_GE(grip_min, 17.0) << "N: above the constant 15 N";
  EXPECT_LE(grip_max, 25.0) << "N";
  EXPECT_LE(use_max, 0.75) << "the contacts' own friction use, after the first second";
}

}  // namespace
