// Arms from URDF: the PUMA written as a URDF from its published table gives the dynamics models/
// puma560_gripper.xml gives (M less the MJCF's motor armature, which a URDF cannot state; g), reads its effort
// and velocity limits, and a weld-grasp cell of two such arms, grasps declared and angles solved, carries the
// box; a URDF without inertials and a grasp frame on no link are one-line errors.

#include "io/urdf_arm.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <fstream>
#include <cstdlib>
#include <random>

#include "coopmanip/model/robot_model.hpp"
#include "coopmanip/sim/closed_loop.hpp"
#include "io/input_error.hpp"
#include "io/run_summary.hpp"
#include "io/scenario.hpp"
#include "support/cell_yaml.hpp"
#include "support/puma_urdf.hpp"
#include "support/run_command.hpp"
#include "support/scratch.hpp"

namespace {

using namespace coopmanip;
using model::ArmVector;

// The converted arms go to the test process's scratch folder, not the user's cache (removed at exit).
const bool kCacheInScratch = [] {
  setenv("XDG_CACHE_HOME", test::scratchRoot().c_str(), 1);
  return true;
}();

io::UrdfGraspFrame pumaGraspFrame() {
  io::UrdfGraspFrame frame;
  frame.body = "end_effector";
  frame.position << -0.025, 0, -0.005;
  frame.rotation = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ());
  return frame;
}

// M (dense, the MuJoCo model's own) and g at q.
void massAndGravity(const model::RobotModel& robot, const ArmVector& q, Eigen::MatrixXd& M, Eigen::VectorXd& g) {
  const mjModel* m = robot.mj();
  model::MjDataPtr d(mj_makeData(m));
  mju_copy(d->qpos, q.data(), m->nq);
  mj_forward(m, d.get());
  M.resize(m->nv, m->nv);
  mj_fullM(m, M.data(), d->qM);  // symmetric: row or column major alike
  for (int j = 0; j < m->nv; ++j) M(j, j) -= m->dof_armature[j];
  g = Eigen::Map<const Eigen::VectorXd>(d->qfrc_bias, m->nv);  // at rest: gravity (and nothing else)
}

// M and g of two models of one arm agree (relative to their size) at 20 random poses, the gripper half closed;
// `also` sees every pose.
void expectSameDynamics(const model::RobotModel& a, const model::RobotModel& b, double tolerance, unsigned seed,
                        const std::function<void(const ArmVector&)>& also = {}) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int k = 0; k < 20; ++k) {
    ArmVector q(7);
    for (int j = 0; j < 6; ++j) q[j] = u(rng);
    q[6] = 0.03;
    Eigen::MatrixXd M1, M2;
    Eigen::VectorXd g1, g2;
    massAndGravity(a, q, M1, g1);
    massAndGravity(b, q, M2, g2);
    EXPECT_LT((M1 - M2).cwiseAbs().maxCoeff(), tolerance * (1.0 + M2.cwiseAbs().maxCoeff())) << "trial " << k;
    EXPECT_LT((g1 - g2).cwiseAbs().maxCoeff(), tolerance * (1.0 + g2.cwiseAbs().maxCoeff())) << "trial " << k;
    if (also) also(q);
  }
}

TEST(UrdfArm, ThePumaFromItsTableHasTheDynamicsOfItsMjcf) {
  const std::string urdf = test::writeTempFile("puma.urdf", test::pumaUrdf());
  const std::string mjcf = io::urdfArmFile(urdf, pumaGraspFrame(), "arms.robot1");
  const model::RobotModel from_urdf(mjcf, Eigen::Isometry3d::Identity(), Eigen::Vector3d(0, 0, -9.8));
  const model::RobotModel ours(test::sourcePath("models/puma560_gripper.xml"), Eigen::Isometry3d::Identity(),
                               Eigen::Vector3d(0, 0, -9.8));
  ASSERT_EQ(from_urdf.dof(), 7);
  ASSERT_EQ(from_urdf.armDof(), 6);
  expectSameDynamics(from_urdf, ours, 1e-9, 5, [&](const ArmVector& q) {  // and the grasp frame where the site is
    model::RobotData d1(from_urdf), d2(ours);
    model::update(from_urdf, d1, q, ArmVector::Zero(7));
    model::update(ours, d2, q, ArmVector::Zero(7));
    EXPECT_TRUE(model::graspPose(from_urdf, d1).isApprox(model::graspPose(ours, d2), 1e-12));
  });
  // What MuJoCo 2.2.2's URDF import drops: the effort and velocity limits.
  EXPECT_EQ(from_urdf.torqueLimits(), ours.torqueLimits());
  for (int j = 0; j < 7; ++j) EXPECT_DOUBLE_EQ(from_urdf.velocityLimits()[j], 3.0);
  EXPECT_DOUBLE_EQ(from_urdf.lowerLimits()[6], -0.005);
  EXPECT_DOUBLE_EQ(from_urdf.upperLimits()[6], 0.068);
  EXPECT_FALSE(std::isfinite(from_urdf.lowerLimits()[0])) << "continuous: no range";
  // The same URDF and frame: the same file, written once.
  EXPECT_EQ(io::urdfArmFile(urdf, pumaGraspFrame(), "arms.robot1"), mjcf);
}

// An independent twin: MuJoCo's own URDF import (its compile tool, six significant digits in what it writes).
TEST(UrdfArm, MuJoCosOwnImportOfTheSameUrdfAgrees) {
  const std::string urdf = test::writeTempFile("puma_for_mujoco.urdf", test::pumaUrdf());
  const std::string theirs = urdf + ".xml";
  std::remove(theirs.c_str());  // mujoco-compile asks before it overwrites
  ASSERT_EQ(test::runCommand("mujoco-compile " + urdf + " " + theirs).exit_code, 0);
  std::ifstream in(theirs);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto body = text.find("<body name=\"end_effector\"");
  ASSERT_NE(body, std::string::npos) << text;
  text.insert(text.find('>', body) + 1, "<site name=\"grasp\" pos=\"-0.025 0 -0.005\" quat=\"0 0 0 1\"/>");
  std::ofstream(theirs) << text;
  const model::RobotModel mujocos(theirs, Eigen::Isometry3d::Identity(), Eigen::Vector3d(0, 0, -9.8));
  const model::RobotModel ours(io::urdfArmFile(urdf, pumaGraspFrame(), "arms.robot1"), Eigen::Isometry3d::Identity(),
                               Eigen::Vector3d(0, 0, -9.8));
  expectSameDynamics(ours, mujocos, 1e-5, 9);
  // What MuJoCo 2.2.2's import drops and ours keeps.
  EXPECT_FALSE(std::isfinite(mujocos.torqueLimits()[1]));
  EXPECT_DOUBLE_EQ(ours.torqueLimits()[1], 186.4);
}

std::string urdfCell(const std::string& urdf, const std::string& grasp_frame) {
  std::string arms = "arms:\n";
  for (const auto& [name, y] : {std::pair{"robot1", "-0.6"}, std::pair{"robot2", "0.6"}})
    arms += std::string("  - {name: ") + name + ", model: " + urdf + ", base: {position: [0.15, " + y + ", 0]}" +
            grasp_frame + "}\n";
  return arms +
         "object: {size: [0.35, 0.35, 0.05], mass: 0.5, inertia: [0.0012, 0.0012, 0.0022], position: [0, 0.005, 0.405],\n"
         "  grasps: {robot1: {face: -y, offset: [0, 0.0124, -0.0044]}, robot2: {face: +y, offset: [0, -0.012, -0.0014]}}}\n"
         "grasp: {type: weld}\n";
}

TEST(UrdfArm, AWeldCellOfUrdfArmsFromItsGraspsCarriesTheBox) {
  const std::string urdf = test::writeTempFile("puma.urdf", test::pumaUrdf());
  const io::Scenario s = io::loadScenario(
      test::writeTempFile("urdf_cell.yaml",
                          urdfCell(urdf, ", grasp_frame: {body: end_effector, position: [-0.025, 0, -0.005], rpy_deg: [0, 0, 180]}")),
      {});
  ASSERT_EQ(s.solved.size(), 2u);
  EXPECT_EQ(s.cell.arms[0].names.gripper_joint, "gripper");
  EXPECT_EQ(s.cell.arms[0].names.wrist_site, "") << "a URDF has no wrist sensor";
  const sim::LoopModel model(s.loop);
  sim::LoopData data(model);
  data.setpoint = s.setpoint;
  sim::reset(model, data);
  io::RunSummary summary;
  summary.describeCell(model, data);
  for (int k = 0; k < 4000; ++k) {
    ASSERT_EQ(sim::cycle(model, data), nullptr) << "t = " << data.sample.t;
    summary.add(data.sample);
  }
  const auto f = summary.figures();
  EXPECT_LE(f.tracking_rms_m, 1e-3);
  EXPECT_LE(f.tracking_max_m, 3e-3);
  EXPECT_NEAR(f.tension_meas_mean_N, -15.0, 0.05);
}

TEST(UrdfArm, BadUrdfArmsNameTheLinkAndTheField) {
  const auto load = [](const std::string& urdf, const std::string& frame) {
    try {
      io::loadScenario(test::writeTempFile("bad_urdf_cell.yaml", urdfCell(urdf, frame)), {});
    } catch (const io::InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const std::string frame = ", grasp_frame: {body: end_effector, position: [-0.025, 0, -0.005]}";
  const std::string bare = load(test::writeTempFile("bare.urdf", test::pumaUrdf(false)), frame);
  EXPECT_NE(bare.find("arms.robot1.model: link 'base' has no <inertial> with a mass: joint 'shoulder_yaw' moves it"),
            std::string::npos)
      << bare;
  const std::string urdf = test::writeTempFile("puma.urdf", test::pumaUrdf());
  const std::string no_frame = load(urdf, "");
  EXPECT_NE(no_frame.find("arms.robot1.grasp_frame.body: a URDF has no grasp frame: name the link it is on"),
            std::string::npos)
      << no_frame;
  const std::string wrong = load(urdf, ", grasp_frame: {body: palm}");
  EXPECT_NE(wrong.find("arms.robot1.grasp_frame.body: no link named 'palm'"), std::string::npos) << wrong;
  const std::string broken = load(test::writeTempFile("broken.urdf", "<robot name=\"x\"><link name=\"a\"/>"), frame);
  EXPECT_NE(broken.find("arms.robot1.model: not a URDF urdfdom can read"), std::string::npos) << broken;
}

}  // namespace
