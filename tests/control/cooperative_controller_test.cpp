// The cooperative controller: its phase switch rule, its torques against the naive twin, the internal forces
// it commands, and no allocation in the control step.

#include "coopmanip/control/cooperative_controller.hpp"

#include <gtest/gtest.h>

#include "coopmanip/sim/closed_loop.hpp"
#include "support/alloc_counter.hpp"
#include "support/naive_controller.hpp"
#include "support/reference_scene.hpp"

namespace {

using namespace coopmanip;

struct Scene {
  explicit Scene(const std::vector<std::string>& overrides = {})
      : scenario(test::referenceScenario(overrides)), model(scenario.loop), data(model) {
    data.setpoint = scenario.setpoint;
    sim::reset(model, data);
  }
  void runUntil(double t) {
    while (data.world.mj->time < t - 1e-9) sim::cycle(model, data);
  }
  io::Scenario scenario;
  sim::LoopModel model;
  sim::LoopData data;
};

TEST(CooperativeController, SwitchesAfterMoreThan40StillCycles) {
  Scene s;
  control::Measurement<sim::kN> in;
  for (int i = 0; i < 2; ++i) sim::armState(s.model.world, s.data.world, i, in.arms[i]);
  sim::objectState(s.model.world, s.data.world, in.object);
  for (int i = 0; i < 2; ++i) in.arms[i].qd.setZero();
  control::ControlOutput<sim::kN> out;
  auto steps = [&](int n) {
    for (int k = 0; k < n; ++k) {
      control::step(s.model.controller, s.data.controller, in, s.data.setpoint, out);
      in.t += 0.001;
    }
  };
  steps(40);
  EXPECT_EQ(s.data.controller.mode, control::Mode::kStabilising);
  steps(1);
  EXPECT_EQ(s.data.controller.mode, control::Mode::kCooperative);
  EXPECT_EQ(out.mode, control::Mode::kStabilising) << "the switching cycle still sends stabilising torques";
  steps(1);
  EXPECT_EQ(out.mode, control::Mode::kCooperative);
  EXPECT_DOUBLE_EQ(s.data.controller.cooperative_start, in.t - 0.001) << "the trajectory starts with it";

  // A gripper still moving keeps it stabilising; a blip restarts the count.
  s.data.controller = control::ControllerData<sim::kN>(s.model.controller);
  in.arms[1].qd[6] = 0.2;
  steps(100);
  EXPECT_EQ(s.data.controller.mode, control::Mode::kStabilising);
  in.arms[1].qd[6] = 0.0;
  steps(30);
  in.arms[0].qd[6] = -0.15;
  steps(1);
  in.arms[0].qd[6] = 0.0;
  steps(40);
  EXPECT_EQ(s.data.controller.mode, control::Mode::kStabilising);
  steps(1);
  EXPECT_EQ(s.data.controller.mode, control::Mode::kCooperative);
}

TEST(CooperativeController, TorquesMatchTheNaiveTwinWhileCarrying) {
  Scene s({"controller.internal_feedback=false"});  // the twin is the homework's controller: no sensed loops
  int compared = 0;
  for (double t : {0.5, 1.1, 2.3, 3.7}) {
    s.runUntil(t);
    ASSERT_EQ(s.data.controller.mode, control::Mode::kCooperative);
    control::Measurement<sim::kN> in;
    for (int i = 0; i < 2; ++i) sim::armState(s.model.world, s.data.world, i, in.arms[i]);
    sim::objectState(s.model.world, s.data.world, in.object);
    in.t = s.data.world.mj->time;
    control::ControlOutput<sim::kN> out;
    control::step(s.model.controller, s.data.controller, in, s.data.setpoint, out);
    const std::vector<double> mismatch =
        test::twinMismatch(s.model.controller, s.data.controller, in, s.data.setpoint, out);
    for (int i = 0; i < 2; ++i) {
      EXPECT_LT(mismatch[i], 1e-8) << "arm " << i + 1 << " at t = " << t;
      ++compared;
    }
    // The grasp wrenches carry the asked internal forces and the object's own dynamics, nothing of the arms'.
    EXPECT_NEAR(s.data.controller.grasp.tensions(out.f_cmd)[0], -15.0, 1e-9);
    EXPECT_LT(s.data.controller.grasp.internalMoments(out.m_cmd).cwiseAbs().maxCoeff(), 1e-9);
    const model::Vector6 resultant = s.data.controller.grasp.resultant(out.f_cmd, out.m_cmd);
    EXPECT_NEAR(resultant[2], 0.5 * 9.8, 1.0)
        << "the grasps hold the object's weight (plus its acceleration)";
  }
  EXPECT_EQ(compared, 8);
}

TEST(CooperativeController, TheControlStepAndTheClosedLoopCycleAllocateNothing) {
  if (!test::allocationCountingAvailable()) GTEST_SKIP() << "allocations are not counted in sanitizer builds";
  Scene s;
  s.runUntil(0.5);
  ASSERT_EQ(s.data.controller.mode, control::Mode::kCooperative);
  control::ControlOutput<sim::kN> out;
  {
    test::AllocationCounter counter;
    for (int k = 0; k < 200; ++k) {
      s.data.measurement.t += 0.001;
      control::step(s.model.controller, s.data.controller, s.data.measurement, s.data.setpoint, out);
    }
    EXPECT_EQ(counter.count(), 0u) << "control::step allocated";
  }
  {
    test::AllocationCounter counter;
    for (int k = 0; k < 200; ++k) sim::cycle(s.model, s.data);
    EXPECT_EQ(counter.count(), 0u) << "sim::cycle allocated";
  }
  // The optimal internal forces with every sensed loop: the feedback, the reflex, the disturbance observer.
  Scene sensed({"controller.internal_forces=optimal", "controller.internal_feedback=true",
                "controller.disturbance_observer=true"});
  sensed.runUntil(0.5);
  ASSERT_EQ(sensed.data.controller.mode, control::Mode::kCooperative);
  {
    test::AllocationCounter counter;
    for (int k = 0; k < 200; ++k) sim::cycle(sensed.model, sensed.data);
    EXPECT_EQ(counter.count(), 0u) << "sim::cycle with the sensed loops allocated";
  }
  // The stabilising and safe modes too.
  Scene fresh;
  {
    test::AllocationCounter counter;
    for (int k = 0; k < 20; ++k) sim::cycle(fresh.model, fresh.data);
    EXPECT_EQ(counter.count(), 0u) << "stabilising cycles allocated";
  }
  control::latchSafe(fresh.model.controller, fresh.data.controller, fresh.data.measurement,
                     fresh.data.output);
  {
    test::AllocationCounter counter;
    for (int k = 0; k < 20; ++k) sim::cycle(fresh.model, fresh.data);
    EXPECT_EQ(counter.count(), 0u) << "safe cycles allocated";
  }
}

// A gap in the measurements (the link to the simulation lost for 0.7 s) is not time the sensed error
// persisted: the internal force PI and the grip's release take one control period from it, not the gap. Taken
// whole, the integral jumped by ki e 0.7 s at the first measurement after it and the pads slid off the box.
TEST(CooperativeController, AGapInTheMeasurementsIsOneControlPeriodToTheIntegrators) {
  // The reference scene (the sensed internal force feedback and the slip reflex on), twice: runs are
  // deterministic, so both reach the same state; then one measurement a period later and one 0.7 s later.
  auto corrected = [](double gap) {
    Scene s;
    EXPECT_TRUE(s.model.controller.gains.internal_feedback);
    EXPECT_DOUBLE_EQ(s.model.controller.gains.period, 0.001) << "1 / control.rate";
    s.runUntil(1.0);
    EXPECT_EQ(s.data.controller.mode, control::Mode::kCooperative);
    control::Measurement<sim::kN> in = s.data.measurement;
    in.t += gap;
    control::Setpoint setpoint = s.data.setpoint;
    setpoint.internal_tensions.array() -= 4.0;  // 4 N more squeeze asked than the wrists sense
    const double before = s.data.output.tension_correction[0];
    control::ControlOutput<sim::kN> out;
    control::step(s.model.controller, s.data.controller, in, setpoint, out);
    return std::array<double, 3>{out.tension_correction[0] - before, out.tensions[0] - out.tensions_sensed[0],
                                 s.model.controller.gains.feedback_ki};
  };
  const auto [after_one_period, error, ki] = corrected(0.001);
  const auto [after_the_gap, error_after_gap, ki_too] = corrected(0.7);
  ASSERT_GT(std::abs(error), 2.0) << "N: the error the PI integrates";
  EXPECT_NEAR(after_one_period, ki * error * 0.001, 1e-4) << "N: one period of the error";
  EXPECT_NEAR(after_the_gap, ki * error_after_gap * 0.001, 1e-4)
      << "N, not ki e 0.7 s = " << ki * error * 0.7;
}

TEST(CooperativeController, SafeTorquesAreGravityMinusDampingClampedAndNeverNaN) {
  Scene s(
      {"controller.internal_feedback=false"});  // the gripper force as set, not as the slip reflex raised it
  s.runUntil(0.3);
  control::Measurement<sim::kN> in = s.data.measurement;
  in.arms[0].q[2] = std::numeric_limits<double>::quiet_NaN();  // a broken sensor
  control::ControlOutput<sim::kN> out;
  control::latchSafe(s.model.controller, s.data.controller, in, out);
  EXPECT_EQ(s.data.controller.mode, control::Mode::kSafe);
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(Eigen::VectorXd(out.torques[i]).allFinite()) << "arm " << i + 1;
    EXPECT_LE(Eigen::VectorXd(out.torques[i]).head(6).cwiseAbs().maxCoeff(),
              s.model.controller.gains.torque_limit);
  }
  // Arm 2's measurement was fine: its torques are g - A k_d qdot for it, plus the gripper force.
  model::RobotData rd(s.model.controller.arms[1]);
  model::update(s.model.controller.arms[1], rd, in.arms[1].q, in.arms[1].qd);
  model::ArmVector Mqd;
  model::multiplyMass(s.model.controller.arms[1], rd, rd.qd, Mqd);
  model::ArmVector expected = rd.g - s.model.controller.gains.safe_damping * Mqd;
  expected[6] += s.model.controller.gains.gripper_force;
  EXPECT_LT((Eigen::VectorXd(out.torques[1]) - Eigen::VectorXd(expected)).cwiseAbs().maxCoeff(), 1e-9);
}

}  // namespace
