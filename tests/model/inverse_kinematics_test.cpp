// Inverse kinematics on the arms' own models: random poses the arm can take are found again from the
// deterministic seeds (residual, joint ranges less their margin), a redundant arm's self-motion goes to its
// posture, an unreachable target says how far it stayed, and the ranking prefers margin and manipulability.

#include "coopmanip/model/inverse_kinematics.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "support/cell_yaml.hpp"

namespace {

using namespace coopmanip;
using model::ArmVector;

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Isometry3d mount(double x, double y, double yaw) {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() << x, y, 0.0;
  X_WB.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return X_WB;
}

// A pose the arm takes at random joint angles (inside its ranges less 10 deg; free joints within +-pi).
Eigen::Isometry3d reachablePose(const model::RobotModel& robot, model::RobotData& data, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ArmVector q = ArmVector::Zero(robot.dof());
  for (int j = 0; j < robot.armDof(); ++j) {
    const double lo = std::isfinite(robot.lowerLimits()[j]) ? robot.lowerLimits()[j] + 10 * kDeg : -3.0;
    const double hi = std::isfinite(robot.upperLimits()[j]) ? robot.upperLimits()[j] - 10 * kDeg : 3.0;
    q[j] = lo + u(rng) * (hi - lo);
  }
  model::update(robot, data, q, ArmVector::Zero(robot.dof()));
  return model::graspPose(robot, data);
}

model::IkSolution bestOfSeeds(const model::RobotModel& robot, model::RobotData& data,
                              const Eigen::Isometry3d& target, int seeds = 32) {
  std::vector<model::IkSolution> solutions;
  for (const ArmVector& seed : model::ikSeeds(robot, seeds, ArmVector(), 0.0))
    solutions.push_back(model::solveIk(robot, data, target, seed, ArmVector()));
  return model::rankSolutions(std::move(solutions)).front();
}

class EveryArm : public ::testing::TestWithParam<const char*> {};

TEST_P(EveryArm, FindsPosesItCanTakeWithinItsRanges) {
  const model::RobotModel robot(test::sourcePath(GetParam()), mount(0.2, -0.5, 0.7), Eigen::Vector3d(0, 0, -9.8));
  model::RobotData data(robot);
  std::mt19937 rng(11);
  int found = 0;
  const int trials = 20;
  for (int k = 0; k < trials; ++k) {
    const Eigen::Isometry3d target = reachablePose(robot, data, rng);
    const model::IkSolution s = bestOfSeeds(robot, data, target);
    if (!s.converged) continue;
    ++found;
    model::update(robot, data, s.q, ArmVector::Zero(robot.dof()));
    const Eigen::Isometry3d X_WG = model::graspPose(robot, data);
    EXPECT_LT((X_WG.translation() - target.translation()).norm(), 1e-5) << "trial " << k;
    EXPECT_LT(Eigen::AngleAxisd(X_WG.linear() * target.linear().transpose()).angle(), 1e-4) << "trial " << k;
    for (int j = 0; j < robot.armDof(); ++j) {
      if (!std::isfinite(robot.lowerLimits()[j])) continue;
      EXPECT_GE(s.q[j], robot.lowerLimits()[j] + 5 * kDeg - 1e-9) << "trial " << k << " joint " << j + 1;
      EXPECT_LE(s.q[j], robot.upperLimits()[j] - 5 * kDeg + 1e-9) << "trial " << k << " joint " << j + 1;
    }
    EXPECT_GT(s.manipulability, 0.0);
  }
  // The targets came from poses inside the ranges less 10 deg: the solver, kept 5 deg inside, finds them all.
  EXPECT_EQ(found, trials);
}

INSTANTIATE_TEST_SUITE_P(InverseKinematics, EveryArm,
                         ::testing::Values("models/puma560_gripper.xml", "models/panda.xml"));

TEST(InverseKinematics, ARedundantArmTakesTheSolutionNearestItsPosture) {
  const model::RobotModel robot(test::sourcePath("models/panda.xml"), mount(0, 0, 0), Eigen::Vector3d(0, 0, -9.8));
  model::RobotData data(robot);
  ArmVector posture = ArmVector::Zero(robot.dof());
  posture.head(7) << 0.2, -0.3, 0.1, -2.0, 0.1, 1.8, 0.7;
  model::update(robot, data, posture, ArmVector::Zero(robot.dof()));
  const Eigen::Isometry3d target = model::graspPose(robot, data);
  // From a seed far from the posture, the self-motion is pulled back to it: the posture itself solves it.
  ArmVector seed = posture;
  seed.head(7) += ArmVector::Constant(7, 0.4).head(7);
  const model::IkSolution s = model::solveIk(robot, data, target, seed, posture);
  ASSERT_TRUE(s.converged);
  EXPECT_LT((s.q - posture).head(7).norm(), 1e-2);
  // Without the pull it stays elsewhere on the self-motion manifold.
  model::IkOptions no_pull;
  no_pull.posture_gain = 0.0;
  const model::IkSolution free = model::solveIk(robot, data, target, seed, posture, no_pull);
  ASSERT_TRUE(free.converged);
  EXPECT_GT((free.q - posture).head(7).norm(), 0.05);
}

TEST(InverseKinematics, AnUnreachableTargetSaysHowFarItStayed) {
  const model::RobotModel robot(test::sourcePath("models/panda.xml"), mount(0, 0, 0), Eigen::Vector3d(0, 0, -9.8));
  model::RobotData data(robot);
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.translation() << 1.6, 0.0, 0.3;  // the Panda reaches about 0.86 m from its shoulder
  const model::IkSolution s = bestOfSeeds(robot, data, target, 8);
  EXPECT_FALSE(s.converged);
  EXPECT_GT(s.position_error, 0.5);
  EXPECT_LT(s.position_error, 1.0);
}

TEST(InverseKinematics, RankingPrefersMarginThenManipulabilityAndDropsRepeats) {
  model::IkSolution a, b, c, d;
  a.q = ArmVector::Constant(6, 0.1);
  a.converged = true;
  a.limit_margin = 1.0;  // beyond the 30 deg that count
  a.manipulability = 0.2;
  b = a;
  b.q[0] = 0.5;
  b.manipulability = 0.3;  // same counted margin, more manipulable: first
  c = b;
  c.q[1] = 0.9;
  c.limit_margin = 2 * kDeg;  // close to a limit: last of the converged
  d = a;
  d.q[2] += 1e-5;  // a repeat of a
  model::IkSolution far = a;
  far.converged = false;
  const auto ranked = model::rankSolutions({far, c, a, d, b});
  ASSERT_EQ(ranked.size(), 4u);
  EXPECT_EQ(ranked[0].manipulability, 0.3);
  EXPECT_EQ(ranked[0].limit_margin, 1.0);
  EXPECT_EQ(ranked[1].q, a.q);
  EXPECT_EQ(ranked[2].limit_margin, 2 * kDeg);
  EXPECT_FALSE(ranked[3].converged);
}

TEST(InverseKinematics, SeedsAreDeterministicAndInsideTheRanges) {
  const model::RobotModel robot(test::sourcePath("models/panda.xml"), mount(0, 0, 0), Eigen::Vector3d(0, 0, -9.8));
  const auto seeds = model::ikSeeds(robot, 16, ArmVector(), 0.01);
  const auto again = model::ikSeeds(robot, 16, ArmVector(), 0.01);
  ASSERT_EQ(seeds.size(), 16u);
  for (std::size_t k = 0; k < seeds.size(); ++k) {
    EXPECT_EQ(seeds[k], again[k]);
    for (int j = 0; j < robot.armDof(); ++j) {
      EXPECT_GE(seeds[k][j], robot.lowerLimits()[j]);
      EXPECT_LE(seeds[k][j], robot.upperLimits()[j]);
    }
    for (int j = robot.armDof(); j < robot.dof(); ++j) EXPECT_EQ(seeds[k][j], 0.01);
  }
}

}  // namespace
