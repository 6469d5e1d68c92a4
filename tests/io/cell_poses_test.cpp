// The cell from its task, as a scenario file states it: grasps declared on the object and the arms' initial
// poses solved onto them; full-pose trajectories (waypoints, a CSV); and every bad input a one-line error
// naming the field.

#include "io/cell_poses.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <numbers>

#include "coopmanip/model/robot_model.hpp"
#include "io/input_error.hpp"
#include "support/input_error_of.hpp"
#include "io/scenario.hpp"
#include "support/reference_scene.hpp"
#include "support/run_command.hpp"

namespace {

using namespace coopmanip;

constexpr double kDeg = std::numbers::pi / 180.0;

using test::errorOf;

io::Scenario solvedReference(const std::vector<std::string>& set = {}) {
  return io::loadScenario(test::writeTempFile("box_from_grasps.yaml", test::referenceBoxFromGrasps()), set);
}

Eigen::Isometry3d graspSiteAt(const sim::CellArm& arm) {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = arm.q_WB.toRotationMatrix();
  X_WB.translation() = arm.p_WB;
  const model::RobotModel robot(arm.model_file, X_WB, Eigen::Vector3d(0, 0, -9.8), arm.names);
  model::RobotData data(robot);
  model::update(robot, data, arm.q0, model::ArmVector::Zero(robot.dof()));
  return model::graspPose(robot, data);
}

TEST(CellPoses, FaceGraspsPutEachGraspSiteOnItsFrame) {
  const io::Scenario s = solvedReference();
  ASSERT_EQ(s.solved.size(), 2u);
  ASSERT_EQ(s.cell.object.grasps.size(), 2u);
  for (const sim::ObjectGrasp& g : s.cell.object.grasps) {
    const sim::CellArm& arm = g.arm == "robot1" ? s.cell.arms[0] : s.cell.arms[1];
    const Eigen::Isometry3d target = sim::objectPose(s.cell.object) * g.X_OG;
    const Eigen::Isometry3d at = graspSiteAt(arm);
    EXPECT_LT((at.translation() - target.translation()).norm(), 1e-6) << g.arm;
    EXPECT_LT(Eigen::AngleAxisd(at.linear() * target.linear().transpose()).angle(), 1e-5) << g.arm;
    // x goes into the box through the face, z down across its thickness.
    const double into = g.arm == "robot1" ? 1.0 : -1.0;
    EXPECT_NEAR(at.linear().col(0).y(), into, 1e-9) << g.arm;
    EXPECT_NEAR(at.linear().col(2).z(), -1.0, 1e-9) << g.arm;
  }
  // The homework's grasp points, as the offsets say.
  EXPECT_LT((graspSiteAt(s.cell.arms[0]).translation() - Eigen::Vector3d(0, -0.1576, 0.4006)).norm(), 2e-4);
}

TEST(CellPoses, TheYamlOfTheSolvedPosesPastesBackToTheSamePoses) {
  const io::Scenario s = solvedReference();
  const YAML::Node yaml = YAML::Load(io::solvedPosesYaml(s));
  ASSERT_EQ(yaml["arms"].size(), 2u);
  std::vector<std::string> set;
  for (const YAML::Node& arm : yaml["arms"]) {
    std::string list;
    for (const YAML::Node& q : arm["initial_q_deg"]) list += (list.empty() ? "" : ",") + q.as<std::string>();
    set.push_back("arms." + arm["name"].as<std::string>() + ".initial_q_deg=[" + list + "]");
  }
  const io::Scenario pasted = solvedReference(set);
  EXPECT_TRUE(pasted.solved.empty()) << "angles given: nothing solved";
  for (int i = 0; i < 2; ++i)
    EXPECT_LT((pasted.cell.arms[i].q0 - s.cell.arms[i].q0).cwiseAbs().maxCoeff(), 1e-3 * kDeg + 1e-9);
  const std::string text = io::solvedPosesYaml(s);
  EXPECT_NE(text.find("# residual 0.000 mm, 0.000 deg"), std::string::npos) << text;
  EXPECT_NE(text.find("manipulability 0.2"), std::string::npos) << text;
}

TEST(CellPoses, BadGraspsNameTheArmAndTheField) {
  const auto load = [](const std::vector<std::string>& set) { return errorOf([&] { solvedReference(set); }); };
  EXPECT_EQ(load({}), "(no error)");
  const std::string off = load({"object.grasps={robot1: {position: [0, -0.3, 0]}, robot2: {face: +y}}"});
  EXPECT_NE(off.find("object.grasps.robot1: the grasp point (0.000, -0.300, 0.000) m (object axes) is off the "
                     "object"),
            std::string::npos)
      << off;
  EXPECT_NE(load({"object.grasps={robot1: {face: -y}, robot3: {face: +y}}"})
                .find("object.grasps.robot3: no arm named 'robot3' (the arms: robot1, robot2)"),
            std::string::npos);
  EXPECT_NE(load({"object.grasps={robot1: {face: -w}, robot2: {face: +y}}"})
                .find("object.grasps.robot1.face: expected one of: +x, -x, +y, -y, +z, -z"),
            std::string::npos);
  EXPECT_NE(load({"object.grasps={robot1: {face: -y, position: [0, 0, 0]}, robot2: {face: +y}}"})
                .find("not both"),
            std::string::npos);
  const std::string far = load({"object.position=[0, 0.005, 1.6]"});
  EXPECT_NE(far.find("object.grasps.robot1: 'robot1' cannot reach its grasp frame at"), std::string::npos) << far;
  EXPECT_NE(far.find("out of reach by"), std::string::npos) << far;
  // The PUMA's finger closed 5 cm: it starts inside the 5 cm box (the weld grasp has no pads to close).
  const std::string closed = load({"arms.robot1.initial_gripper=0.05"});
  EXPECT_NE(closed.find("arms.robot1.initial_gripper: at its grasp 'robot1''s hand is "), std::string::npos) << closed;
  EXPECT_NE(closed.find(" mm inside the object: open the gripper enough for the object"), std::string::npos) << closed;
  EXPECT_EQ(load({"arms.robot1.initial_gripper=0.05", "grasp.type=weld"}), "(no error)");
  const std::string none = load({"object.grasps={robot1: {face: -y}}"});
  EXPECT_NE(none.find("arms.robot2.initial_q_deg: expected 6 numbers"), std::string::npos) << none;
  EXPECT_NE(none.find("or declare its grasp in object.grasps"), std::string::npos) << none;
}

TEST(CellPoses, WaypointsAndTheirOrientationsComeFromTheFile) {
  const io::Scenario s = test::referenceScenario(
      {"trajectory.waypoints=[{t: 0, position: [0, 0, 0.4]}, {t: 2, position: [0, 0, 0.5], rpy_deg: [20, 0, 0]},"
       " {t: 4, position: [0, 0, 0.4], quaternion: [1, 0, 0, 0]}]"});
  ASSERT_EQ(s.setpoint.trajectory.type, control::TrajectoryType::kWaypoints);
  const control::DesiredState mid = control::sample(s.setpoint.trajectory, 2.0);
  EXPECT_NEAR(mid.p.z(), 0.5, 1e-12);
  EXPECT_NEAR(mid.q_WO.angularDistance(Eigen::Quaterniond::Identity()), 20 * kDeg, 1e-9);
  const io::Scenario held = test::referenceScenario({"trajectory.rpy_deg=[0, 0, 30]"});
  EXPECT_NEAR(control::sample(held.setpoint.trajectory, 1.0).q_WO.angularDistance(Eigen::Quaterniond::Identity()),
              30 * kDeg, 1e-9);
}

TEST(CellPoses, BadWaypointsNameTheWaypointAndTheField) {
  const auto load = [](const std::string& waypoints) {
    return errorOf([&] { test::referenceScenario({"trajectory.waypoints=" + waypoints}); });
  };
  EXPECT_NE(load("[{t: 0, position: [0, 0, 0.4]}, {t: 1, position: [0, 0, 0.4]}, {t: 1, position: [0, 0, 0.5]}]")
                .find("trajectory.waypoints[3].t: expected a time after the previous waypoint's (1 s)"),
            std::string::npos);
  EXPECT_NE(load("[{t: 0, position: [0, 0, 0.4], quaternion: [0, 0, 0, 0]}]")
                .find("trajectory.waypoints[1].quaternion: expected a quaternion of nonzero length"),
            std::string::npos);
  EXPECT_NE(load("[{t: 0, place: [0, 0, 0.4]}]").find("trajectory.waypoints[1]: expected {t: s, position:"),
            std::string::npos);
  EXPECT_NE(errorOf([] { test::referenceScenario({"trajectory.type=waypoints"}); })
                .find("trajectory.waypoints: trajectory.type waypoints needs a list of waypoints"),
            std::string::npos);
}

TEST(CellPoses, ACsvPathIsReadAndItsFaultsNamed) {
  std::string csv = "t, x, y, z, qw, qx, qy, qz\n";
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.01 * k, a = 0.1 * std::sin(t);
    csv += std::to_string(t) + ", 0, " + std::to_string(a) + ", 0.4, " + std::to_string(std::cos(a / 2)) +
           ", 0, 0, " + std::to_string(std::sin(a / 2)) + "\n";
  }
  const std::string file = test::writeTempFile("path.csv", csv);
  const io::Scenario s = test::referenceScenario({"trajectory.file=" + file});
  ASSERT_EQ(s.setpoint.trajectory.type, control::TrajectoryType::kFile);
  const control::DesiredState d = control::sample(s.setpoint.trajectory, 0.5);
  EXPECT_NEAR(d.p.y(), 0.1 * std::sin(0.5), 1e-5);
  EXPECT_NEAR(d.v.y(), 0.1 * std::cos(0.5), 1e-3);
  const auto load = [](const std::string& name, const std::string& text) {
    return errorOf([&] { test::referenceScenario({"trajectory.file=" + test::writeTempFile(name, text)}); });
  };
  EXPECT_NE(load("no_qz.csv", "t,x,y,z,qw,qx,qy\n0,0,0,0.4,1,0,0\n").find(":1: trajectory.file: expected a header "
                                                                         "with the columns t, x, y, z, qw, qx, qy, "
                                                                         "qz; no column 'qz'"),
            std::string::npos);
  EXPECT_NE(load("zero.csv", "t,x,y,z,qw,qx,qy,qz\n0,0,0,0.4,1,0,0,0\n0.1,0,0,0.4,0,0,0,0\n")
                .find(":3: trajectory.file: expected a quaternion qw, qx, qy, qz of nonzero length"),
            std::string::npos);
  EXPECT_NE(load("back.csv", "t,x,y,z,qw,qx,qy,qz\n0,0,0,0.4,1,0,0,0\n0,0,0,0.4,1,0,0,0\n")
                .find(":3: trajectory.file: column t: times must increase"),
            std::string::npos);
  EXPECT_NE(load("text.csv", "t,x,y,z,qw,qx,qy,qz\n0,0,zero,0.4,1,0,0,0\n").find("column y: expected a number, got 'zero'"),
            std::string::npos);
  EXPECT_NE(load("uneven.csv", "t,x,y,z,qw,qx,qy,qz\n0,0,0,0.4,1,0,0,0\n0.1,0,0,0.4,1,0,0,0\n0.5,0,0,0.4,1,0,0,0\n")
                .find("trajectory.file: sample 2 at t = 0.1"),
            std::string::npos);
}

}  // namespace
