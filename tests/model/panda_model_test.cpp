// models/panda.xml against the published numbers it was written from (../docs/models.md): forward kinematics
// against Franka's modified-DH table at random joint angles, link masses (Gaz et al.), joint ranges, speed
// and torque limits; and how coopmanip reads the hand (fingers last, both squeezing).

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numbers>
#include <random>

#include "coopmanip/model/robot_model.hpp"
#include "support/cell_yaml.hpp"

namespace {

using namespace coopmanip;
using model::ArmVector;

const std::string kPanda = test::sourcePath("models/panda.xml");
constexpr double kPi = std::numbers::pi;

// Franka's modified DH (Craig): T(i-1, i) = RotX(alpha) TransX(a) RotZ(q) TransZ(d).
Eigen::Isometry3d dh(double a, double d, double alpha, double q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.rotate(Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()));
  T.translate(Eigen::Vector3d(a, 0, 0));
  T.rotate(Eigen::AngleAxisd(q, Eigen::Vector3d::UnitZ()));
  T.translate(Eigen::Vector3d(0, 0, d));
  return T;
}

// The hand's tool frame from the table: the flange 0.107 m along link 7's z, the hand turned -pi/4 about it,
// the tool point 0.1034 m along the hand's z.
Eigen::Isometry3d toolFromTable(const ArmVector& q) {
  const double a[7] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088};
  const double d[7] = {0.333, 0, 0.316, 0, 0.384, 0, 0};
  const double alpha[7] = {0, -kPi / 2, kPi / 2, kPi / 2, -kPi / 2, kPi / 2, kPi / 2};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int j = 0; j < 7; ++j) T = T * dh(a[j], d[j], alpha[j], q[j]);
  T.translate(Eigen::Vector3d(0, 0, 0.107));
  T.rotate(Eigen::AngleAxisd(-kPi / 4, Eigen::Vector3d::UnitZ()));
  T.translate(Eigen::Vector3d(0, 0, 0.1034));
  return T;
}

TEST(PandaModel, ForwardKinematicsEqualTheDhTable) {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  // a mount that is not the identity
  X_WB.translation() << 0.3, -0.7, 0.05;
  X_WB.rotate(Eigen::AngleAxisd(0.9, Eigen::Vector3d::UnitZ()));
  const model::RobotModel robot(kPanda, X_WB, Eigen::Vector3d(0, 0, -9.8));
  model::RobotData data(robot);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    ArmVector q = ArmVector::Zero(robot.dof());
    for (int j = 0; j < robot.armDof(); ++j)
      q[j] = robot.lowerLimits()[j] + u(rng) * (robot.upperLimits()[j] - robot.lowerLimits()[j]);
    model::update(robot, data, q, ArmVector::Zero(robot.dof()));
    const Eigen::Isometry3d X_BG = X_WB.inverse() * model::graspPose(robot, data);
    const Eigen::Isometry3d expected = toolFromTable(q);
    EXPECT_LT((X_BG.translation() - expected.translation()).norm(), 1e-9) << "sample " << k;
    // The grasp frame's axes are the hand's turned: x along the approach (hand z), z along the squeeze (-y).
    const Eigen::Matrix3d R_BH = X_BG.linear() * robot.R_EG().transpose();
    EXPECT_LT((R_BH - expected.linear()).norm(), 1e-9) << "sample " << k;
    EXPECT_LT((X_BG.linear().col(0) - expected.linear().col(2)).norm(), 1e-9);
    EXPECT_LT((X_BG.linear().col(2) + expected.linear().col(1)).norm(), 1e-9);
  }
}

TEST(PandaModel, MassesAndLimitsEqualThePublishedTables) {
  const model::RobotModel robot(kPanda, Eigen::Isometry3d::Identity(), Eigen::Vector3d(0, 0, -9.8));
  const mjModel* m = robot.mj();
  // Gaz et al. 2019, links 1-7; the hand and its two fingers from Franka's specifications.
  const double link_mass[7] = {4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 0.735522};
  for (int j = 0; j < 7; ++j) {
    const std::string link = "link" + std::to_string(j + 1);
    EXPECT_DOUBLE_EQ(m->body_mass[mj_name2id(m, mjOBJ_BODY, link.c_str())], link_mass[j]) << link;
  }
  EXPECT_DOUBLE_EQ(m->body_mass[robot.endEffectorBody()], 0.73);
  double total = 0.0;
  for (int b = 1; b < m->nbody; ++b) total += m->body_mass[b];
  EXPECT_NEAR(total, 16.062132 + 0.73 + 2 * 0.015, 1e-9);

  ASSERT_EQ(robot.armDof(), 7);
  ASSERT_EQ(robot.dof(), 9);  // and two fingers
  EXPECT_EQ(robot.gripperDof(), 7);
  EXPECT_TRUE(robot.isFinger(8));
  const double q_min[7] = {-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973};
  const double q_max[7] = {2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973};
  const double qd_max[7] = {2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61};
  const double tau_max[7] = {87, 87, 87, 87, 12, 12, 12};
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(robot.lowerLimits()[j], q_min[j]) << "joint " << j + 1;
    EXPECT_EQ(robot.upperLimits()[j], q_max[j]) << "joint " << j + 1;
    EXPECT_EQ(robot.velocityLimits()[j], qd_max[j]) << "joint " << j + 1;
    EXPECT_EQ(robot.torqueLimits()[j], tau_max[j]) << "joint " << j + 1;
  }
  for (int j = 7; j < 9; ++j) {  // each finger: 0 (open, 0.08 m between the pads) to 0.04 m of travel
    EXPECT_EQ(robot.lowerLimits()[j], 0.0);
    EXPECT_EQ(robot.upperLimits()[j], 0.04);
    EXPECT_EQ(robot.torqueLimits()[j], 70.0);
  }
  EXPECT_STREQ(robot.jointName(3), "joint4");
}

// Open, the pads' inner faces are 0.08 m apart (Franka's opening); each finger's travel closes 1:1.
TEST(PandaModel, ThePadsOpenToTheHandsWidthAndMeetWhenClosed) {
  std::string error(1000, '\0');
  mjModel* m = mj_loadXML(kPanda.c_str(), nullptr, error.data(), static_cast<int>(error.size()));
  ASSERT_NE(m, nullptr) << error;
  mjData* d = mj_makeData(m);
  const int left = mj_name2id(m, mjOBJ_GEOM, "finger_left_pad");
  const int right = mj_name2id(m, mjOBJ_GEOM, "finger_right_pad");
  const int site = mj_name2id(m, mjOBJ_SITE, "grasp");
  for (const double travel : {0.0, 0.015, 0.04}) {
    mju_zero(d->qpos, m->nq);
    d->qpos[7] = d->qpos[8] = travel;
    mj_kinematics(m, d);
    const Eigen::Map<const Eigen::Vector3d> pl(d->geom_xpos + 3 * left), pr(d->geom_xpos + 3 * right);
    const double gap = (pl - pr).norm() - 2 * m->geom_size[3 * left + 1];
    EXPECT_NEAR(gap, 0.08 - 2 * travel, 1e-12) << "travel " << travel;
    const Eigen::Map<const Eigen::Vector3d> g(d->site_xpos + 3 * site);
    EXPECT_LT((0.5 * (pl + pr) - g).norm(), 1e-12) << "the grasp site is midway between the pads";
  }
  mj_deleteData(d);
  mj_deleteModel(m);
}

}  // namespace
