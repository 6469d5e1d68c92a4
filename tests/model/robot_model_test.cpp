// The arm model against independent twins: Jacobians and Jdot qdot against finite differences of link points,
// the mass-matrix solve against a dense solve, gravity torques against the dynamics they must cancel.

#include "coopmanip/model/robot_model.hpp"

#include <gtest/gtest.h>

#include <malloc.h>

#include <Eigen/Dense>
#include <fstream>
#include <iterator>
#include <random>

#include "support/gantry_arm.hpp"
#include "support/reference_scene.hpp"
#include "support/run_command.hpp"
#include "support/scratch.hpp"

namespace {

using namespace coopmanip;
using model::ArmJacobian;
using model::ArmVector;

const std::string kArm = test::sourcePath("models/puma560_gripper.xml");

// A base pose that is not the identity, so every world/base transform is exercised.
Eigen::Isometry3d tiltedBase() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, -0.5, 0.8).normalized())).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0.15, -0.6, 0.1);
  return X;
}

ArmVector randomState(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  ArmVector v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

// World position of a point fixed on `body` (given in body coordinates) at joint positions q.
Eigen::Vector3d pointAt(const model::RobotModel& robot, model::RobotData& data, const ArmVector& q, int body,
                        const Eigen::Vector3d& p_L) {
  model::update(robot, data, q, ArmVector::Zero(q.size()));
  return model::linkPose(robot, data, body) * p_L;
}

TEST(RobotModel, LoadsTheArmAndItsNames) {
  const model::RobotModel robot(kArm, tiltedBase(), Eigen::Vector3d(0, 0, -9.8));
  EXPECT_EQ(robot.dof(), 7);
  EXPECT_EQ(robot.gripperDof(), 6);
  EXPECT_NEAR(robot.p_EG().x(), -0.025, 1e-12);
  EXPECT_NEAR(robot.p_EG().z(), -0.005, 1e-12);
}

// The PUMA's joint limits come from its model's motors (the reference setup's effort limits); an override
// replaces them, one value for all joints or one per joint.
TEST(RobotModel, TorqueLimitsComeFromTheModelUnlessOverridden) {
  const model::RobotModel robot(kArm, tiltedBase(), Eigen::Vector3d(0, 0, -9.8));
  model::ArmVector efforts(7);
  efforts << 97.6, 186.4, 89.4, 24.2, 20.1, 21.3, 21.3;
  EXPECT_EQ(robot.torqueLimits(), efforts);
  const model::RobotModel all(kArm, tiltedBase(), Eigen::Vector3d(0, 0, -9.8), {},
                              model::ArmVector::Constant(1, 50));
  EXPECT_EQ(all.torqueLimits(), model::ArmVector::Constant(7, 50.0));
  efforts[1] = 30.0;
  const model::RobotModel each(kArm, tiltedBase(), Eigen::Vector3d(0, 0, -9.8), {}, efforts);
  EXPECT_EQ(each.torqueLimits()[1], 30.0);
  EXPECT_THROW(
      model::RobotModel(kArm, tiltedBase(), Eigen::Vector3d::Zero(), {}, model::ArmVector::Constant(3, 9)),
      model::ModelError);
  // A model without actuators says nothing: no limit of its own.
  const model::RobotModel gantry(test::writeTempFile("gantry_limits.xml", test::kGantryArm),
                                 Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero(),
                                 {"end_effector", "grasp", ""});
  EXPECT_TRUE(gantry.torqueLimits().array().isInf().all());
}

TEST(RobotModel, BadFilesAndNamesAreClearErrors) {
  EXPECT_THROW(
      model::RobotModel("/nonexistent/arm.xml", Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero()),
      model::ModelError);
  model::ArmNames names;
  names.end_effector_body = "hand";
  try {
    model::RobotModel robot(kArm, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero(), names);
    FAIL() << "expected ModelError";
  } catch (const model::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("'hand'"), std::string::npos) << e.what();
  }
}

// Bytes the heap holds now (small blocks and mmapped ones).
std::size_t heapInUse() {
  const struct mallinfo2 info = mallinfo2();
  return info.uordblks + info.hblkhd;
}

// An arm's model runs its kinematics and inertia, never a contact: its data is sized for that, not for
// MuJoCo's default 1000 constraint rows (tens of MB cleared per data, what loading a cell and every study
// case paid). A file's own <size> still applies.
TEST(RobotModel, AnArmsDataIsSizedForItsKinematics) {
  const model::RobotModel robot(kArm, tiltedBase(), Eigen::Vector3d(0, 0, -9.8));
  const std::size_t before = heapInUse();
  const model::RobotData data(robot);
  const std::size_t bytes = heapInUse() - before;
  EXPECT_LT(bytes, 512u * 1024u) << "an arm's data took " << bytes << " bytes";

  // The same arm with a <size> of its own (the PUMA's file names no other file).
  const std::string sized = (test::scratchRoot() / "arm_with_size.xml").string();
  std::ifstream in(kArm);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t root = text.find('>', text.find("<mujoco"));
  text.insert(root + 1, "<size njmax=\"50\" nconmax=\"20\"/>");
  std::ofstream(sized) << text;
  const model::RobotModel own(sized, tiltedBase(), Eigen::Vector3d(0, 0, -9.8));
  EXPECT_EQ(own.mj()->njmax, 50);
  EXPECT_EQ(own.mj()->nconmax, 20);
}

TEST(RobotModel, JacobianMatchesFiniteDifferencesOfLinkPoints) {
  const model::RobotModel robot(kArm, tiltedBase(), Eigen::Vector3d(0, 0, -9.8));
  model::RobotData data(robot);
  std::mt19937 rng(7);
  const int n = robot.dof();
  const double h = 1e-6;
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const ArmVector q = randomState(rng, n, 3.0);
    const int body = 1 + trial % 7;  // every link
    const Eigen::Vector3d p_L = randomState(rng, 3, 0.3).head<3>();
    const Eigen::Vector3d p_W = pointAt(robot, data, q, body, p_L);
    const Eigen::Matrix3d R = model::linkPose(robot, data, body).linear();
    ArmJacobian J;
    model::jacobian(robot, data, body, p_W, J);
    for (int j = 0; j < n; ++j) {
      ArmVector qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      // One state after the other (the data holds the last one asked for: not two calls in one expression,
      // whose order the language leaves open; clang and gcc differ).
      const Eigen::Vector3d p_plus = pointAt(robot, data, qp, body, p_L);
      const Eigen::Matrix3d Rp = model::linkPose(robot, data, body).linear();
      const Eigen::Vector3d p_minus = pointAt(robot, data, qm, body, p_L);
      const Eigen::Matrix3d Rm = model::linkPose(robot, data, body).linear();
      const Eigen::Vector3d v_fd = (p_plus - p_minus) / (2 * h);
      const Eigen::Matrix3d dR = (Rp - Rm) / (2 * h) * R.transpose();  // skew(w)
      const Eigen::Vector3d w_fd(dR(2, 1), dR(0, 2), dR(1, 0));
      worst = std::max(worst, (J.col(j).head<3>() - v_fd).cwiseAbs().maxCoeff());
      worst = std::max(worst, (J.col(j).tail<3>() - w_fd).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst, 1e-7);
}

TEST(RobotModel, BiasAccelerationMatchesFiniteDifferencesOfJqdot) {
  const model::RobotModel robot(kArm, tiltedBase(), Eigen::Vector3d(0, 0, -9.8));
  model::RobotData data(robot);
  std::mt19937 rng(11);
  const int n = robot.dof();
  const double h = 1e-6;
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const ArmVector q = randomState(rng, n, 3.0);
    const ArmVector qd = randomState(rng, n, 2.0);
    const int body = 1 + trial % 7;
    const Eigen::Vector3d p_L = randomState(rng, 3, 0.3).head<3>();
    // Twist of the moving point along q(t) = q + t qd (qddot = 0).
    auto twist = [&](double t) {
      const ArmVector qt = q + t * qd;
      const Eigen::Vector3d p_W = pointAt(robot, data, qt, body, p_L);
      ArmJacobian J;
      model::jacobian(robot, data, body, p_W, J);
      return model::Vector6(J * qd);
    };
    const model::Vector6 fd = (twist(h) - twist(-h)) / (2 * h);
    const Eigen::Vector3d p_W = pointAt(robot, data, q, body, p_L);
    model::update(robot, data, q, qd);
    const model::Vector6 a = model::biasAcceleration(robot, data, body, p_W);
    worst = std::max(worst, (a - fd).cwiseAbs().maxCoeff() / (1.0 + fd.cwiseAbs().maxCoeff()));
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(RobotModel, MassSolveMatchesADenseSolve) {
  const model::RobotModel robot(kArm, tiltedBase(), Eigen::Vector3d(0, 0, -9.8));
  model::RobotData data(robot);
  std::mt19937 rng(3);
  const int n = robot.dof();
  for (int trial = 0; trial < 20; ++trial) {
    model::update(robot, data, randomState(rng, n, 3.0), randomState(rng, n, 1.0));
    Eigen::MatrixXd M(n, n);
    mj_fullM(robot.mj(), M.data(), data.mj->qM);  // symmetric: row/column order does not matter
    ASSERT_TRUE(M.isApprox(M.transpose(), 1e-12));
    ASSERT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff(), 0.0);
    ArmJacobian Y(6, n), X;
    Y = Eigen::MatrixXd::Random(6, n);
    model::solveMassRows(robot, data, Y, X);
    const Eigen::MatrixXd expected = M.ldlt().solve(Eigen::MatrixXd(Y.transpose())).transpose();
    EXPECT_LT((Eigen::MatrixXd(X) - expected).cwiseAbs().maxCoeff(), 1e-9);
    // The factor's half: with Z = Y L^-T and z = L^-1 b, Z Z^T = Y A^-1 Y^T and Z z = Y A^-1 b.
    ArmJacobian Z;
    model::solveFactorRows(robot, data, Y, Z);
    const Eigen::MatrixXd YAY = Eigen::MatrixXd(Y) * M.ldlt().solve(Eigen::MatrixXd(Y.transpose()));
    EXPECT_LT((Eigen::MatrixXd(Z) * Eigen::MatrixXd(Z).transpose() - YAY).cwiseAbs().maxCoeff(),
              1e-9 * (1.0 + YAY.norm()));
    const ArmVector b = randomState(rng, n, 1.0);
    ArmVector z;
    model::solveFactor(robot, data, b, z);
    const Eigen::VectorXd YAb = Eigen::MatrixXd(Y) * M.ldlt().solve(Eigen::VectorXd(b));
    EXPECT_LT((Eigen::MatrixXd(Z) * Eigen::VectorXd(z) - YAb).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + YAb.norm()));
    ArmVector x = randomState(rng, n, 1.0), Mx;
    model::multiplyMass(robot, data, x, Mx);
    EXPECT_LT((Eigen::VectorXd(Mx) - M * Eigen::VectorXd(x)).cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST(RobotModel, GravityTorquesHoldTheArmStillInAnyBasePose) {
  // An independent twin: MuJoCo's forward dynamics of the same arm, with the base tilted by rotating gravity.
  const Eigen::Isometry3d X_WB = tiltedBase();
  const Eigen::Vector3d g_W(0, 0, -9.8);
  const model::RobotModel robot(kArm, X_WB, g_W);
  model::RobotData data(robot);
  std::mt19937 rng(5);
  mjData* d = mj_makeData(robot.mj());
  for (int trial = 0; trial < 20; ++trial) {
    ArmVector q = randomState(rng, robot.dof(), 3.0);
    q[robot.gripperDof()] = 0.02;  // inside the gripper's range: no limit force
    model::update(robot, data, q, ArmVector::Zero(robot.dof()));
    mju_copy(d->qpos, q.data(), robot.dof());
    mju_zero(d->qvel, robot.dof());
    for (int j = 0; j < robot.dof(); ++j) d->qfrc_applied[j] = data.g[j];
    mj_forward(robot.mj(), d);
    for (int j = 0; j < robot.dof(); ++j) EXPECT_NEAR(d->qacc[j], 0.0, 1e-8) << "joint " << j;
    // The gravity vector really is rotated into the base frame.
    const Eigen::Vector3d g_B(robot.mj()->opt.gravity[0], robot.mj()->opt.gravity[1],
                              robot.mj()->opt.gravity[2]);
    EXPECT_LT((X_WB.linear() * g_B - g_W).norm(), 1e-12);
  }
  mj_deleteData(d);
}

}  // namespace
