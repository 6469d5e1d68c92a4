// coopmanip's own recursive pass over an arm twin against MuJoCo's stages (mj_kinematics, mj_comPos, mj_crb,
// mj_comVel, mj_rne): every field it fills, for the PUMA with its gripper (a chain ending in a slide), the
// Panda with its hand (a tree: two fingers) and the synthetic gantry (slides first), at random states.

#include "model/recursive_dynamics.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include "coopmanip/model/robot_model.hpp"
#include "support/cell_yaml.hpp"
#include "support/gantry_arm.hpp"
#include "support/run_command.hpp"

namespace {

using namespace coopmanip;

Eigen::Isometry3d tiltedBase() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(-0.2, 0.5, 0.8).normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0.3, -0.2, 0.1);
  return X;
}

double maxDiff(const mjtNum* a, const mjtNum* b, int n) {
  double out = 0.0;
  for (int i = 0; i < n; ++i) out = std::max(out, std::abs(a[i] - b[i]));
  return out;
}

void expectSameAsMuJoCo(const model::RobotModel& robot, const char* what) {
  ASSERT_NE(robot.tree(), nullptr) << what << ": its bodies carry one hinge or slide each";
  const mjModel* m = robot.mj();
  const int nv = m->nv, nb = m->nbody;
  model::RobotData ours(robot), theirs(robot);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), speed(-2.0, 2.0);
  for (int trial = 0; trial < 20; ++trial) {
    for (int k = 0; k < nv; ++k) {
      const bool slide = m->jnt_type[m->dof_jntid[k]] == mjJNT_SLIDE;
      ours.mj->qpos[k] = theirs.mj->qpos[k] = slide ? 0.05 * angle(rng) : angle(rng);
      ours.mj->qvel[k] = theirs.mj->qvel[k] = speed(rng);
    }
    std::array<double, model::kMaxArmDof * model::kMaxArmDof> M{};
    std::array<double, model::kMaxArmDof> bias{};
    model::detail::treeStages(m, *robot.tree(), ours.mj.get(), M.data(), bias.data());
    model::updateWithMuJoCo(robot, theirs);
    const mjData* a = ours.mj.get();
    const mjData* b = theirs.mj.get();
    const double tol = 1e-12;
    SCOPED_TRACE(std::string(what) + ", trial " + std::to_string(trial));
    EXPECT_LT(maxDiff(a->xpos, b->xpos, 3 * nb), tol) << "xpos";
    EXPECT_LT(maxDiff(a->xmat, b->xmat, 9 * nb), tol) << "xmat";
    EXPECT_LT(maxDiff(a->xipos, b->xipos, 3 * nb), tol) << "xipos";
    EXPECT_LT(maxDiff(a->ximat, b->ximat, 9 * nb), tol) << "ximat";
    EXPECT_LT(maxDiff(a->xanchor, b->xanchor, 3 * m->njnt), tol) << "xanchor";
    EXPECT_LT(maxDiff(a->xaxis, b->xaxis, 3 * m->njnt), tol) << "xaxis";
    EXPECT_LT(maxDiff(a->site_xpos, b->site_xpos, 3 * m->nsite), tol) << "site_xpos";
    EXPECT_LT(maxDiff(a->site_xmat, b->site_xmat, 9 * m->nsite), tol) << "site_xmat";
    EXPECT_LT(maxDiff(a->subtree_com, b->subtree_com, 3 * nb), tol) << "subtree_com";
    EXPECT_LT(maxDiff(a->cdof, b->cdof, 6 * nv), tol) << "cdof";
    EXPECT_LT(maxDiff(a->cvel, b->cvel, 6 * nb), 1e-11) << "cvel";
    EXPECT_LT(maxDiff(a->cdof_dot, b->cdof_dot, 6 * nv), 1e-11) << "cdof_dot";
    EXPECT_LT(maxDiff(a->qM, b->qM, m->nM), tol) << "qM";
    EXPECT_LT(maxDiff(M.data(), theirs.L.data(), nv * nv), tol) << "dense M";
    EXPECT_LT(maxDiff(bias.data(), theirs.h.data(), nv), 1e-10) << "bias forces";
  }
}

TEST(RecursiveDynamics, ThePumaWithItsGripperIsMuJoCosOwn) {
  expectSameAsMuJoCo(model::RobotModel(test::sourcePath("models/puma560_gripper.xml"), tiltedBase(),
                                       Eigen::Vector3d(0, 0, -9.8)),
                     "PUMA");
}

TEST(RecursiveDynamics, ThePandaWithItsTwoFingersIsMuJoCosOwn) {
  expectSameAsMuJoCo(
      model::RobotModel(test::sourcePath("models/panda.xml"), tiltedBase(), Eigen::Vector3d(0, 0, -9.8)),
      "Panda");
}

TEST(RecursiveDynamics, TheGantrysSlidesAreMuJoCosOwn) {
  const std::string path = coopmanip::test::writeTempFile("recursive_gantry.xml", test::kGantryArm);
  model::ArmNames names;
  names.gripper_joint = "";
  expectSameAsMuJoCo(model::RobotModel(path, tiltedBase(), Eigen::Vector3d(0, 0, -9.8), names), "gantry");
}

TEST(RecursiveDynamics, ABodyWithTwoJointsIsLeftToMuJoCo) {
  const char* xml = R"(<mujoco><worldbody><body><inertial pos="0 0 0" mass="1" diaginertia="0.1 0.1 0.1"/>
    <joint type="hinge" axis="0 0 1"/><joint type="hinge" axis="0 1 0"/></body></worldbody></mujoco>)";
  const std::string path = coopmanip::test::writeTempFile("two_joints.xml", xml);
  char error[256] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
  ASSERT_NE(m, nullptr) << error;
  EXPECT_FALSE(model::detail::treeOf(m).has_value());
  mj_deleteModel(m);
}

}  // namespace
