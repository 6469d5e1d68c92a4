// The joint disturbance observer on the real simulation: what it estimates of joint friction and of a wrong
// arm model from the measured joints, the torques sent and the wrist sensors, and what taking it off the
// torques does to tracking and to the internal forces.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "coopmanip/sim/closed_loop.hpp"
#include "io/scenario.hpp"
#include "support/reference_scene.hpp"

namespace {

using namespace coopmanip;

// After the first cooperative second: the object's tracking error, the tension error, and the observer's
// estimates on the arm joints (the largest, and the largest of what it takes off).
struct ObservedRun {
  double tracking_max = 0.0;   // m
  double tension_rms = 0.0;    // N, measured - commanded
  double estimate_max = 0.0;   // N m, the largest estimate on any arm joint
  double estimate_rms = 0.0;   // N m, over the arm joints and cycles
  double taken_off_max = 0.0;  // N m, the largest applied (bounded) estimate
  bool dropped = false;
};

ObservedRun observedRun(const std::vector<std::string>& extra, double duration) {
  std::vector<std::string> settings = {"controller.internal_forces=optimal",
                                       "controller.internal_feedback=true"};
  settings.insert(settings.end(), extra.begin(), extra.end());
  const io::Scenario scenario = test::referenceScenario(settings);
  const sim::LoopModel model(scenario.loop);
  sim::LoopData data(model);
  data.setpoint = scenario.setpoint;
  sim::reset(model, data);
  ObservedRun r;
  double tension_sum = 0.0, estimate_sum = 0.0;
  long coop = 0, counted = 0, joints = 0;
  const long cycles = std::lround(duration / model.control_period);
  for (long k = 0; k < cycles; ++k) {
    sim::cycle(model, data);
    const sim::Sample& s = data.sample;
    if (s.mode == control::Mode::kSafe) r.dropped = true;
    if (s.mode != control::Mode::kCooperative || ++coop <= 1000) continue;
    r.tracking_max = std::max(r.tracking_max, (s.desired.p - s.object.p_WC).norm());
    const double e = s.tension_meas[0] - s.tension_cmd[0];
    tension_sum += e * e;
    ++counted;
    for (int i = 0; i < 2; ++i) {
      const int na = model.controller.arms[i].armDof();
      const auto estimate = data.controller.disturbance[i].head(na);
      r.estimate_max = std::max(r.estimate_max, estimate.cwiseAbs().maxCoeff());
      estimate_sum += estimate.squaredNorm();
      joints += na;
      r.taken_off_max = std::max(r.taken_off_max, data.output.disturbance[i].cwiseAbs().maxCoeff());
    }
  }
  r.tension_rms = std::sqrt(tension_sum / std::max(1L, counted));
  r.estimate_rms = std::sqrt(estimate_sum / std::max(1L, joints));
  std::printf(
      "tracking max %.2f mm, tension error %.3f N RMS, estimate %.3f N m max, %.3f N m RMS, taken off "
      "%.3f N m max%s\n",
      1e3 * r.tracking_max, r.tension_rms, r.estimate_max, r.estimate_rms, r.taken_off_max,
      r.dropped ? ", dropped" : "");
  return r;
}

const std::string kObserver = "controller.disturbance_observer=true";

TEST(DisturbanceObserver, TakesOutJointFriction) {
  const ObservedRun without = observedRun({"errors.joint_friction=1"}, 4.0);
  const ObservedRun with = observedRun({"errors.joint_friction=1", kObserver}, 4.0);
  EXPECT_GT(without.tracking_max, 0.010) << "m: the homework's soft gains lag the friction";
  EXPECT_FALSE(with.dropped);
  EXPECT_LE(with.tracking_max, 0.003) << "m";
  EXPECT_LE(with.tension_rms, 0.5) << "N";
  // What it sees is the friction: up to the 1 N m Coulomb friction of a sliding joint, no more.
  EXPECT_GT(with.estimate_max, 0.5) << "N m";
  EXPECT_LE(with.estimate_max, 1.3) << "N m";
  EXPECT_EQ(without.taken_off_max, 0.0) << "off: nothing is taken off the torques";
}

TEST(DisturbanceObserver, TakesOutAWrongArmsMass) {
  const ObservedRun without = observedRun({"errors.arm_mass=[0.85, 1]"}, 4.0);
  const ObservedRun with = observedRun({"errors.arm_mass=[0.85, 1]", kObserver}, 4.0);
  EXPECT_GT(without.tracking_max, 0.006) << "m: the lighter arm's model overestimates its weight";
  EXPECT_FALSE(with.dropped);
  EXPECT_LE(with.tracking_max, 0.003) << "m";
  EXPECT_LE(with.tension_rms, 0.3) << "N";
}

TEST(DisturbanceObserver, SeesLittleWhereTheModelsAreRight) {
  const ObservedRun with = observedRun({kObserver}, 3.0);
  EXPECT_FALSE(with.dropped);
  EXPECT_LE(with.estimate_rms, 0.05) << "N m: what the wrist sensors and the arm models leave unexplained";
  EXPECT_LE(with.tracking_max, 0.003) << "m";
}

TEST(DisturbanceObserver, WhatItTakesOffStaysWithinItsBound) {
  const ObservedRun with =
      observedRun({"errors.joint_friction=1", kObserver, "controller.observer_limit=0.3"}, 2.0);
  EXPECT_GT(with.estimate_max, 0.3) << "N m: the friction is larger than the bound...";
  EXPECT_LE(with.taken_off_max, 0.3 + 1e-12) << "N m: ...and only the bound is taken off";
}

}  // namespace
