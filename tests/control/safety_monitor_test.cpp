// The safety monitor on hand-made cycles: each fault trips with a message that says what and where, the first
// one latches, and a clean cycle passes.

#include "coopmanip/control/safety_monitor.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "support/reference_scene.hpp"

namespace {

using namespace coopmanip;
using control::SafetyKind;

class SafetyMonitorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const io::Scenario s = test::referenceScenario();
    model.arms.emplace_back(s.cell.arms[0].model_file, Eigen::Isometry3d::Identity(), Eigen::Vector3d(0, 0, -9.8));
    model.arms.emplace_back(s.cell.arms[0].model_file, Eigen::Isometry3d::Identity(), Eigen::Vector3d(0, 0, -9.8));
    model.arm_names = {"robot1", "robot2"};
    for (int i = 0; i < 2; ++i) {
      in.arms[i].q = model::ArmVector::Zero(7);
      in.arms[i].qd = model::ArmVector::Zero(7);
      in.arms[i].q[6] = 0.015;  // closed on the box
      out.torques[i] = model::ArmVector::Constant(7, 10.0);
    }
    in.t = 1.25;
    out.mode = control::Mode::kCooperative;
    out.p_WG << 0, 0, -0.16, 0.16, 0.4, 0.4;
    out.z_WG << 0, 0, 1, -1, 0, 0;  // squeezing along y, toward each other
    in.object.p_WC = Eigen::Vector3d(0, 0, 0.4);
  }
  control::ControllerModel<2> model;
  control::Measurement<2> in;
  control::ControlOutput<2> out;
};

TEST_F(SafetyMonitorTest, CleanCyclesPass) {
  control::SafetyMonitor monitor;
  for (int k = 0; k < 3; ++k) EXPECT_FALSE(monitor.check(model, in, out, {}).has_value());
  EXPECT_FALSE(monitor.latched());
}

TEST_F(SafetyMonitorTest, TorqueOverTheLimitTripsAndLatches) {
  control::SafetyMonitor monitor({.torque_limit = 200.0});
  out.torques[1][2] = -200.5;
  const auto e = monitor.check(model, in, out, {});
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->kind, SafetyKind::kTorqueLimit);
  EXPECT_DOUBLE_EQ(e->t, 1.25);
  EXPECT_NE(e->message.find("robot2 joint 3"), std::string::npos) << e->message;
  EXPECT_TRUE(monitor.latched());
  out.torques[1][2] = 0.0;
  EXPECT_FALSE(monitor.check(model, in, out, {}).has_value());  // latched: reported once
}

TEST_F(SafetyMonitorTest, NonFiniteMeasurementOrTorqueTrips) {
  {
    control::SafetyMonitor monitor;
    in.arms[0].qd[4] = std::numeric_limits<double>::quiet_NaN();
    const auto e = monitor.check(model, in, out, {});
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->kind, SafetyKind::kNonFinite);
    EXPECT_NE(e->message.find("robot1 joint 5"), std::string::npos) << e->message;
    in.arms[0].qd[4] = 0.0;
  }
  {
    control::SafetyMonitor monitor;
    in.object.q_WO.x() = std::numeric_limits<double>::infinity();
    const auto e = monitor.check(model, in, out, {});
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->kind, SafetyKind::kNonFinite);
    in.object.q_WO = Eigen::Quaterniond::Identity();
  }
  {
    control::SafetyMonitor monitor;
    out.torques[0][0] = std::numeric_limits<double>::quiet_NaN();
    const auto e = monitor.check(model, in, out, {});
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->kind, SafetyKind::kNonFinite);
  }
}

TEST_F(SafetyMonitorTest, GripperClosedPastHalfTheObjectIsADrop) {
  control::SafetyMonitor monitor({.drop_gripper_q = 0.025});
  in.arms[1].q[6] = 0.0251;
  const auto e = monitor.check(model, in, out, {});
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->kind, SafetyKind::kDropped);
  EXPECT_NE(e->message.find("robot2 dropped"), std::string::npos) << e->message;
}

TEST_F(SafetyMonitorTest, AGraspSlidingOnTheObjectIsADrop) {
  control::SafetyMonitor monitor({.max_slip = 0.02});
  EXPECT_FALSE(monitor.check(model, in, out, {}).has_value());  // takes the reference
  out.p_WG(1, 0) += 0.004;  // along its squeeze by 4 mm: the pads pressed in, nothing slid
  EXPECT_FALSE(monitor.check(model, in, out, {}).has_value());
  out.p_WG(2, 0) += 0.015;  // down the object's side
  EXPECT_FALSE(monitor.check(model, in, out, {}).has_value());
  in.object.p_WC.z() -= 0.006;  // the object moves away under grasp 1 too: 21 mm in all
  const auto e = monitor.check(model, in, out, {});
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->kind, SafetyKind::kDropped);
  EXPECT_NE(e->message.find("robot1 lost"), std::string::npos) << e->message;
}

TEST_F(SafetyMonitorTest, AHandPushedOffTheObjectsFaceIsADrop) {
  control::SafetyMonitor monitor({.max_separation = 0.006});
  EXPECT_FALSE(monitor.check(model, in, out, {}).has_value());  // takes the reference
  out.p_WG(1, 1) += 0.005;  // grasp 2 along its squeeze (y), 5 mm
  EXPECT_FALSE(monitor.check(model, in, out, {}).has_value());
  out.p_WG(1, 1) += 0.002;  // 7 mm: off the face
  const auto e = monitor.check(model, in, out, {});
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->kind, SafetyKind::kDropped);
  EXPECT_NE(e->message.find("robot2 lost the object: its grasp point moved 7.0 mm along its squeeze"),
            std::string::npos)
      << e->message;
}

TEST_F(SafetyMonitorTest, SimulatorWarningsAndModelFaultsTrip) {
  control::SafetyMonitor a;
  const auto e = a.check(model, in, out, "MuJoCo: bad number in qacc");
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->kind, SafetyKind::kSimulatorWarning);
  EXPECT_EQ(e->message, "MuJoCo: bad number in qacc");
  control::SafetyMonitor b;
  out.model_ok = false;
  const auto f = b.check(model, in, out, {});
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->kind, SafetyKind::kModel);
}

}  // namespace

// A Panda's joints carry ranges and speed limits in its model: past either, the monitor latches and names the
// arm and the joint.
TEST(SafetyMonitorPanda, AJointPastItsRangeOrSpeedTripsNamingArmAndJoint) {
  control::ControllerModel<2> model;
  for (int i = 0; i < 2; ++i)
    model.arms.emplace_back(test::sourcePath("models/panda.xml"), Eigen::Isometry3d::Identity(),
                            Eigen::Vector3d(0, 0, -9.8));
  model.arm_names = {"left", "right"};
  control::Measurement<2> in;
  control::ControlOutput<2> out;
  out.mode = control::Mode::kStabilising;
  out.p_WG.setZero(3, 2);
  for (int i = 0; i < 2; ++i) {
    in.arms[i].q = model::ArmVector::Zero(9);
    in.arms[i].q[3] = -1.5;  // joint 4's range is -3.0718 ... -0.0698
    in.arms[i].q[5] = 1.5;
    in.arms[i].q[7] = in.arms[i].q[8] = 0.015;  // holding a 5 cm object
    in.arms[i].qd = model::ArmVector::Zero(9);
    out.torques[i] = model::ArmVector::Zero(9);
  }
  EXPECT_FALSE(control::SafetyMonitor().check(model, in, out, {}).has_value());

  in.arms[1].q[5] = -0.02;  // joint 6 below -0.0175
  auto e = control::SafetyMonitor().check(model, in, out, {});
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->kind, SafetyKind::kJointLimit);
  EXPECT_NE(e->message.find("right joint 6 (joint6)"), std::string::npos) << e->message;
  EXPECT_EQ(control::safetyKindName(e->kind), "joint_limit");
  in.arms[1].q[5] = 1.5;

  in.arms[0].qd[4] = -2.7;  // joint 5's limit is 2.61 rad/s
  e = control::SafetyMonitor().check(model, in, out, {});
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->kind, SafetyKind::kVelocityLimit);
  EXPECT_NE(e->message.find("left joint 5 (joint5)"), std::string::npos) << e->message;
  in.arms[0].qd[4] = 0.0;

  out.torques[0][6] = 12.5;  // joint 7's limit is 12 N m, from the model's motor
  e = control::SafetyMonitor().check(model, in, out, {});
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->kind, SafetyKind::kTorqueLimit);
  EXPECT_NE(e->message.find("left joint 7"), std::string::npos) << e->message;
}
