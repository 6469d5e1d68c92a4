// Scenario files and --set overrides: the default file is the homework's setup, every documented path can be
// set, and bad input is one clear line naming the field and what was expected.

#include "io/scenario.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "io/input_error.hpp"
#include "support/input_error_of.hpp"
#include "support/gantry_cell.hpp"
#include "support/reference_scene.hpp"
#include "support/run_command.hpp"

namespace {

using namespace coopmanip;

using test::errorOf;

TEST(Scenario, TheDefaultFileIsTheHomeworksSetup) {
  const io::Scenario s = test::referenceScenario();
  EXPECT_EQ(s.name, "two_puma_box");
  EXPECT_DOUBLE_EQ(s.duration, 10.0);
  EXPECT_DOUBLE_EQ(s.loop.gains.kp, 30.0);
  EXPECT_DOUBLE_EQ(s.loop.gains.kv, 10.0);
  EXPECT_DOUBLE_EQ(s.loop.gains.gripper_force, 15.0);
  ASSERT_EQ(s.setpoint.internal_tensions.size(), 1);
  EXPECT_DOUBLE_EQ(s.setpoint.internal_tensions[0], -15.0);
  EXPECT_EQ(s.setpoint.trajectory.type, control::TrajectoryType::kSine);
  EXPECT_DOUBLE_EQ(s.setpoint.trajectory.amplitude, 0.15);
  EXPECT_DOUBLE_EQ(s.setpoint.trajectory.period, 3.0);
  EXPECT_EQ(s.loop.world.grasp, sim::GraspType::kFriction);
  EXPECT_DOUBLE_EQ(s.loop.safety.torque_limit, 200.0);
  // The cell: two PUMAs at the seed's bases, their joint angles in their model's order, the gripper last.
  ASSERT_EQ(s.cell.arms.size(), 2u);
  EXPECT_EQ(s.cell.arms[0].name, "robot1");
  EXPECT_EQ(s.cell.arms[1].name, "robot2");
  EXPECT_TRUE(s.cell.arms[1].p_WB.isApprox(Eigen::Vector3d(0.15, 0.6, 0.0)));
  ASSERT_EQ(s.cell.arms[0].q0.size(), 7);
  EXPECT_NEAR(s.cell.arms[0].q0[2], 212.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(s.cell.arms[1].q0[1], 202.5 * M_PI / 180.0, 1e-12);
  EXPECT_EQ(s.cell.arms[1].q0[6], 0.0);
  EXPECT_EQ(s.cell.object.shape, sim::ObjectShape::kBox);
  EXPECT_TRUE(s.cell.object.size.isApprox(Eigen::Vector3d(0.35, 0.35, 0.05)));
  EXPECT_DOUBLE_EQ(s.loop.object.mass, 0.5);
  EXPECT_DOUBLE_EQ(s.loop.object.I_C(2, 2), 0.0022);
  // The world the loop runs is the one composed from this cell.
  EXPECT_EQ(s.loop.world.arms.size(), 2u);
  EXPECT_NE(s.loop.world.scene_xml.find("<body name=\"robot2\" pos=\"0.15 0.6 0\">"), std::string::npos);
}

TEST(Scenario, ArmsAreSetByName) {
  const io::Scenario s = test::referenceScenario(
      {"arms.robot2.initial_q_deg=[90, 200, -28, -90, 97, 180]", "arms.robot1.base.position=[0.2, -0.6, 0]",
       "arms.robot1.base.rpy_deg=[0, 0, 90]", "arms.robot2.initial_gripper=0.01"});
  EXPECT_NEAR(s.cell.arms[1].q0[1], 200.0 * M_PI / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.cell.arms[1].q0[6], 0.01);
  EXPECT_DOUBLE_EQ(s.cell.arms[0].p_WB.x(), 0.2);
  EXPECT_TRUE((s.cell.arms[0].q_WB * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_NE(s.loop.world.scene_xml.find("<body name=\"robot1\" pos=\"0.2 -0.6 0\" quat="), std::string::npos);
}

TEST(Scenario, ACellOfThreeArmsTakesNineInternalMoments) {
  const std::string arm = test::writeTempFile("gantry.xml", test::kGantryArm);
  std::string text = "arms:\n";
  for (int i = 0; i < 3; ++i)
    text += "  - {name: g" + std::to_string(i + 1) + ", model: " + arm +
            ", gripper_joint: none, base: {position: [" + std::to_string(i) +
            ", 0, 0]}, initial_q_deg: [0, 0, 0, 0, 0, 0]}\n";
  text += "object: {shape: cylinder, size: [0.3, 0.3, 0.1]}\n";
  const std::string file = test::writeTempFile("three.yaml", text);
  const io::Scenario s = io::loadScenario(file, {});
  EXPECT_EQ(s.cell.arms.size(), 3u);
  EXPECT_EQ(s.setpoint.internal_moments.size(), 9);
  EXPECT_EQ(s.cell.arms[2].names.gripper_joint, "");
  EXPECT_EQ(io::loadScenario(file, {"controller.internal_moments=[1, 0, 0, 0, 0, 0, 0, 0, -1]"})
                .setpoint.internal_moments[8],
            -1.0);
  EXPECT_NE(errorOf([&] {
              io::loadScenario(file, {"controller.internal_moments=[0, 0, 0, 0, 0]"});
            }).find("controller.internal_moments: expected 9 numbers"),
            std::string::npos);
  // One tension for every member, or one per member (three for three arms).
  EXPECT_EQ(s.setpoint.internal_tensions.size(), 1);
  const io::Scenario listed = io::loadScenario(file, {"controller.internal_tension=[-5, -6, -7]"});
  ASSERT_EQ(listed.setpoint.internal_tensions.size(), 3);
  EXPECT_EQ(listed.setpoint.internal_tensions[2], -7.0);
  EXPECT_NE(errorOf([&] { io::loadScenario(file, {"controller.internal_tension=[-5, -6]"}); })
                .find("controller.internal_tension: expected a number from -1000 to 1000 (N, negative is "
                      "compression) or a list of 3 of them, one per member, got a list of 2"),
            std::string::npos)
      << errorOf([&] { io::loadScenario(file, {"controller.internal_tension=[-5, -6]"}); });
  // The members may be listed (1-based, either way round), one per tension; bad lists name what is wrong.
  EXPECT_TRUE(s.loop.members.empty()) << "the grasp library's by default";
  const io::Scenario members = io::loadScenario(file, {"controller.members=[[3, 2], [1, 3], [1, 2]]"});
  EXPECT_EQ(members.loop.members, (std::vector<std::array<int, 2>>{{1, 2}, {0, 2}, {0, 1}}));
  for (const auto& [list, why] : std::vector<std::pair<std::string, std::string>>{
           {"[[1, 2]]", "expected 3 members for 3 arms, got 1"},
           {"[[1, 2], [1, 4], [2, 3]]", "[1, 4]: the cell has 3 arms"},
           {"[[1, 2], [2, 1], [1, 3]]", "[1, 2]: listed twice"},
           {"[[1, 1], [1, 2], [2, 3]]", "[1, 1]: a member joins two different arms"},
           {"[[1, 2.5], [1, 3], [2, 3]]", "expected a list of pairs [i, j] of arm numbers from 1 to 8"}}) {
    const std::string setting = "controller.members=" + list;  // (clang 14 captures no structured binding)
    const std::string error = errorOf([&] { io::loadScenario(file, {setting}); });
    EXPECT_NE(error.find("controller.members: " + why), std::string::npos) << list << ": " << error;
  }
  const sim::LoopModel loop(s.loop);  // the composed world runs
  EXPECT_EQ(loop.controller.arms.size(), 3u);
  EXPECT_EQ(loop.controller.arm_names[2], "g3");
}

TEST(Scenario, AnArmsTorqueLimitsAreOneNumberOrOnePerJoint) {
  const io::Scenario one = test::referenceScenario({"arms.robot1.torque_limit=50"});
  EXPECT_EQ(one.cell.arms[0].torque_limits, model::ArmVector::Constant(1, 50.0));
  EXPECT_EQ(one.cell.arms[1].torque_limits.size(), 0) << "the other arm keeps its model's";
  const std::string error = errorOf([] { test::referenceScenario({"arms.robot2.torque_limit=[10, 20]"}); });
  EXPECT_NE(
      error.find("arms.robot2.torque_limit: expected one number or 7 (one per joint of puma560_gripper.xml, "
                 "the gripper's last), got 2"),
      std::string::npos)
      << error;
  EXPECT_NE(errorOf([] {
              test::referenceScenario({"arms.robot2.torque_limit=0"});
            }).find("arms.robot2.torque_limit: expected a number from 0.001 to 1e6"),
            std::string::npos);
}

TEST(Scenario, BadCellsNameTheArmAndTheField) {
  const std::string puma = test::sourcePath("models/puma560_gripper.xml");
  const auto arm = [&](const std::string& name, const std::string& more = "") {
    return "  - name: " + name + "\n    model: " + puma +
           "\n    initial_q_deg: [90, -22.5, 212, 90, 100, 180]\n" + more;
  };
  const auto load = [&](const std::string& text, const std::vector<std::string>& set = {}) {
    return errorOf([&] { io::loadScenario(test::writeTempFile("cell.yaml", text), set); });
  };
  const std::string two = "arms:\n" + arm("left") + arm("right", "    base: {position: [0, 1, 0]}\n");
  EXPECT_EQ(load(two), "(no error)");
  EXPECT_NE(load("arms:\n" + arm("left")).find("arms: expected a list of 2 to 8 arms, got a list of 1"),
            std::string::npos);
  std::string nine = "arms:\n";
  for (int i = 0; i < 9; ++i) nine += arm("a" + std::to_string(i));
  EXPECT_NE(load(nine).find("arms: expected a list of 2 to 8 arms, got a list of 9"), std::string::npos);
  EXPECT_NE(load("arms:\n" + arm("left") + arm("left")).find("two arms are named 'left'"), std::string::npos);
  EXPECT_NE(load("arms:\n" + arm("left") + arm("object")).find("'object' names a part of the world"),
            std::string::npos);
  EXPECT_NE(load("arms:\n" + arm("left") + arm("2nd")).find("arms[2].name: expected a name"),
            std::string::npos);
  EXPECT_NE(load("controller:\n  kp: 30\n").find("arms: expected a list of 2 to 8 arms"), std::string::npos);
  const std::string short_pose = load(two, {"arms.right.initial_q_deg=[1, 2, 3, 4, 5]"});
  EXPECT_NE(short_pose.find("arms.right.initial_q_deg: expected 6 numbers (deg, one per arm joint of "
                            "puma560_gripper.xml), got 5"),
            std::string::npos)
      << short_pose;
  const std::string site = load(two, {"arms.left.grasp_site=palm"});
  EXPECT_NE(site.find("arms.left: "), std::string::npos) << site;
  EXPECT_NE(site.find("palm"), std::string::npos) << site;
  EXPECT_NE(load(two, {"arms.right.gripper_joint=fingers"}).find("fingers"), std::string::npos);
  EXPECT_NE(load(two, {"arms.right.base.position=[0, 0.01, 0]"})
                .find("arms.right.base.position: the bases of 'left' and 'right' are less than 5 cm apart"),
            std::string::npos);
  EXPECT_NE(load(two, {"arms.middle.base.position=[0, 0, 0]"})
                .find("no arm named 'middle' (the arms: left, right)"),
            std::string::npos);
  EXPECT_NE(load(two, {"arms.left.reach=2"}).find("arms.left.reach: unknown setting of an arm"),
            std::string::npos);
  EXPECT_NE(load("arms:\n" + arm("left") + "  - name: right\n    model: nowhere.xml\n")
                .find("arms.right.model: no such file"),
            std::string::npos);
  EXPECT_NE(load(two, {"arms.left.base.quaternion=[1, 1, 0, 0]"}).find("of length 1"), std::string::npos);
  EXPECT_NE(load(two, {"object.shape=cylinder", "object.size=[0.1, 0.2, 0.3]"})
                .find("object.size: a cylinder's size is [diameter, diameter"),
            std::string::npos);
}

TEST(Scenario, TheDocumentedPathsCanAllBeSet) {
  const io::Scenario s =
      test::referenceScenario({"trajectory.type=circle_yz", "trajectory.amplitude=0.1", "trajectory.period=4",
                               "controller.kp=40", "controller.kv=12", "controller.internal_tension=-12",
                               "controller.internal_moments=[0.1, 0, 0, 0, -0.1]", "gripper.force=20",
                               "object.mass=0.6", "grasp.type=weld", "contact.friction=0.7",
                               "sim.timestep=0.0005", "control.rate=500", "safety.torque_limit=150"});
  EXPECT_EQ(s.setpoint.trajectory.type, control::TrajectoryType::kCircleYZ);
  EXPECT_DOUBLE_EQ(s.setpoint.trajectory.amplitude, 0.1);
  EXPECT_DOUBLE_EQ(s.setpoint.trajectory.period, 4.0);
  EXPECT_DOUBLE_EQ(s.loop.gains.kp, 40.0);
  EXPECT_DOUBLE_EQ(s.loop.gains.kv, 12.0);
  EXPECT_DOUBLE_EQ(s.setpoint.internal_tensions[0], -12.0);
  EXPECT_DOUBLE_EQ(s.setpoint.internal_moments[4], -0.1);
  EXPECT_DOUBLE_EQ(s.loop.gains.gripper_force, 20.0);
  EXPECT_DOUBLE_EQ(s.cell.object.mass, 0.6);
  EXPECT_DOUBLE_EQ(s.loop.object.mass, 0.6);
  EXPECT_NE(s.loop.world.scene_xml.find("mass=\"0.6\""), std::string::npos);
  EXPECT_EQ(s.loop.world.grasp, sim::GraspType::kWeld);
  EXPECT_DOUBLE_EQ(*s.loop.world.friction, 0.7);
  EXPECT_DOUBLE_EQ(*s.loop.world.timestep, 0.0005);
  EXPECT_DOUBLE_EQ(s.loop.control_rate, 500.0);
  EXPECT_DOUBLE_EQ(s.loop.safety.torque_limit, 150.0);
  // Every documented field exists in the table.
  std::vector<std::string> paths;
  for (const io::ScenarioField& f : io::scenarioFields()) paths.push_back(f.path);
  for (const char* p :
       {"trajectory.type", "trajectory.amplitude", "trajectory.period", "controller.kp", "controller.kv",
        "controller.internal_tension", "controller.internal_moments", "gripper.force", "object.mass",
        "grasp.type", "contact.friction", "sim.timestep", "control.rate", "safety.torque_limit"})
    EXPECT_NE(std::find(paths.begin(), paths.end(), p), paths.end()) << p;
}

TEST(Scenario, TheEnvironmentsSupportsAreReadAndBadOnesNamed) {
  const io::Scenario s = test::referenceScenario(
      {"environment=[{name: table, position: [0.6, 0, 0.1], size: [0.4, 0.4, 0.2], rpy_deg: [0, 0, 90], "
       "friction: 0.8}, {name: shelf, position: [0, 0, 1.5], size: [1, 1, 0.02], collides_with_arms: true}]"});
  ASSERT_EQ(s.cell.environment.size(), 2u);
  EXPECT_EQ(s.cell.environment[0].name, "table");
  EXPECT_NEAR(s.cell.environment[0].q_W.z(), std::sqrt(0.5), 1e-12);
  EXPECT_EQ(s.cell.environment[0].friction, 0.8);
  EXPECT_TRUE(std::isnan(s.cell.environment[1].friction));
  EXPECT_TRUE(s.cell.environment[1].collides_with_arms);
  EXPECT_NE(s.loop.world.scene_xml.find("name=\"shelf\""), std::string::npos);
  const auto error = [](const std::string& list) { return errorOf([&] { test::referenceScenario({"environment=" + list}); }); };
  EXPECT_NE(error("[{name: t, position: [0, 0, 0]}]").find("environment[1]: expected a box {name, position"), std::string::npos);
  EXPECT_NE(error("[{name: t, position: [0, 0, 0], size: [1, 1, 0], legs: 4}]").find("environment[1].legs: unknown setting of a support"),
            std::string::npos);
  EXPECT_NE(error("[{name: t, position: [0, 0, 0], size: [1, 1, 0]}]").find("environment[1].size: expected 3 numbers"),
            std::string::npos);
  EXPECT_NE(error("[{name: robot1, position: [0, 0, 0], size: [1, 1, 1]}]").find("'robot1' is an arm's name"), std::string::npos);
  EXPECT_NE(error("[{name: ground, position: [0, 0, 0], size: [1, 1, 1]}]").find("names a part of the world"), std::string::npos);
  EXPECT_NE(error("[{name: a, position: [2, 0, 0], size: [1, 1, 1]}, {name: a, position: [3, 0, 0], size: [1, 1, 1]}]")
                .find("environment[2].name: two supports are named 'a'"),
            std::string::npos);
  EXPECT_NE(error("[{name: a, position: [2, 0, 0], size: [1, 1, 1], collides_with_arms: maybe}]")
                .find("collides_with_arms: expected true or false"),
            std::string::npos);
  const std::string base = error("[{name: pedestal, position: [0.15, 0.6, 0.3], size: [0.2, 0.2, 0.6]}]");
  EXPECT_NE(base.find("environment[1]: the support 'pedestal' overlaps arm robot2's base at [0.15, 0.6, 0]"),
            std::string::npos)
      << base;
  EXPECT_EQ(std::count(base.begin(), base.end(), '\n'), 0) << base;
}

io::Scenario pickPlace(const std::vector<std::string>& overrides = {}) {
  return io::loadScenario(test::sourcePath("scenarios/pick_place_box.yaml"), overrides);
}

TEST(Scenario, APickAndPlaceStartsAtThePreGraspsAndPlansItsPathInTheCOMFrame) {
  const io::Scenario s = pickPlace();
  const control::PickPlaceTask& task = s.loop.task;
  ASSERT_EQ(task.type, control::TaskType::kPickAndPlace);
  ASSERT_EQ(task.X_CG.size(), 2u);
  EXPECT_TRUE(task.place_p_WC.isApprox(Eigen::Vector3d(0.2, 0.005, 0.455), 1e-12));
  // Each arm's grasp site starts approach_distance back along its grasp's approach axis.
  for (std::size_t i = 0; i < 2; ++i) {
    const sim::CellArm& arm = s.cell.arms[i];
    Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
    X_WB.translation() = arm.p_WB;
    const model::RobotModel robot(arm.model_file, X_WB, Eigen::Vector3d(0, 0, -9.8), arm.names);
    model::RobotData data(robot);
    model::update(robot, data, arm.q0, model::ArmVector::Zero(robot.dof()));
    const Eigen::Isometry3d X_WG = sim::objectPose(s.cell.object) * s.cell.object.grasps[i].X_OG;
    const Eigen::Vector3d pre = X_WG * Eigen::Vector3d(-task.approach_distance, 0, 0);
    EXPECT_LT((model::graspPose(robot, data).translation() - pre).norm(), 1e-3) << arm.name;
  }
  // The planned path, for the feasibility check: from the start up, over, down to the place.
  const control::DesiredState end = control::sample(s.setpoint.trajectory, 1e3);
  EXPECT_TRUE(end.p.isApprox(task.place_p_WC, 1e-9));
  EXPECT_NEAR(control::sample(s.setpoint.trajectory, 0).p.z(), 0.405, 1e-12);
}

TEST(Scenario, APickAndPlaceNamesWhatItLacksAndAPlaceOutOfReach) {
  const std::string far = errorOf([] { pickPlace({"task.place.position=[1.5, 0, 0.5]"}); });
  EXPECT_NE(far.find("task.place.position: 'robot1' cannot reach its grasp at the place"), std::string::npos) << far;
  EXPECT_EQ(std::count(far.begin(), far.end(), '\n'), 0) << far;
  const std::string phase = errorOf([] { pickPlace({"task.timeout.grab=3"}); });
  EXPECT_NE(phase.find("task.timeout.grab: unknown setting"), std::string::npos) << phase;
  EXPECT_NE(phase.find("task.timeout.grasp"), std::string::npos) << "the allowed ones listed: " << phase;
  const std::string no_grasps = errorOf([] { test::referenceScenario({"task.type=pick_and_place"}); });
  EXPECT_NE(no_grasps.find("object.grasps.robot1: task.type pick_and_place needs every arm's grasp declared"),
            std::string::npos)
      << no_grasps;
  const std::string type = errorOf([] { pickPlace({"task.type=juggle"}); });
  EXPECT_EQ(type, "--set: task.type: expected one of: carry, pick_and_place, got 'juggle'");
  const std::string file = test::writeTempFile("grasps_no_place.yaml", test::referenceBoxFromGrasps());
  const std::string no_place = errorOf([&] { io::loadScenario(file, {"task.type=pick_and_place"}); });
  EXPECT_NE(no_place.find("task.place.position: task.type pick_and_place needs the place"), std::string::npos)
      << no_place;
}

// The schemes: a bad name, a distribution for a scheme that has no wrench to distribute, a pick and place
// under another scheme, each one line naming the field; the internal force modes a scheme has no use for
// are off under it, and the object impedance distributes by G^+ unless told otherwise.
TEST(Scenario, SchemeSettingsAreCheckedAndTheModesTheyHaveNoUseForAreOff) {
  EXPECT_EQ(errorOf([] { test::referenceScenario({"controller.scheme=central"}); }),
            "--set: controller.scheme: expected one of: augmented_object, decentralized, leader_follower, "
            "object_impedance, got 'central'");
  const std::string distribution = errorOf(
      [] { test::referenceScenario({"controller.scheme=leader_follower", "controller.load_distribution=pseudo_inverse"}); });
  EXPECT_NE(distribution.find("controller.load_distribution: leader_follower distributes no object wrench"),
            std::string::npos)
      << distribution;
  EXPECT_EQ(distribution.find('\n'), std::string::npos);
  const std::string task = errorOf([] {
    io::loadScenario(test::sourcePath("scenarios/pick_place_box.yaml"), {"controller.scheme=decentralized"});
  });
  EXPECT_NE(task.find("controller.scheme: decentralized carries; a pick and place's load transfer"),
            std::string::npos)
      << task;
  EXPECT_NE(errorOf([] { test::referenceScenario({"controller.follower.stiffness=-5"}); })
                .find("controller.follower.stiffness: expected a number from 0 to 1e+06 (N/m)"),
            std::string::npos);
  const io::Scenario reference = test::referenceScenario({"controller.internal_forces=optimal"});
  ASSERT_TRUE(reference.loop.gains.internal_feedback) << "the reference scenario feeds the internal forces back";
  const io::Scenario decentralized =
      test::referenceScenario({"controller.scheme=decentralized", "controller.internal_forces=optimal"});
  EXPECT_FALSE(decentralized.loop.gains.internal_feedback);
  EXPECT_EQ(decentralized.loop.gains.internal_forces, control::InternalForceMode::kFixed);
  const io::Scenario impedance = test::referenceScenario({"controller.scheme=object_impedance"});
  EXPECT_TRUE(impedance.loop.gains.internal_feedback) << "its springs' squeeze is fed back";
  EXPECT_EQ(impedance.loop.gains.load_distribution, control::LoadDistribution::kPseudoInverse);
  EXPECT_EQ(test::referenceScenario({"controller.scheme=object_impedance", "controller.load_distribution=virtual_linkage"})
                .loop.gains.load_distribution,
            control::LoadDistribution::kVirtualLinkage);
  EXPECT_EQ(reference.loop.gains.load_distribution, control::LoadDistribution::kVirtualLinkage);
}

TEST(Scenario, BadSetValuesNameTheFieldAndWhatIsAllowed) {
  const std::string unknown = errorOf([] { test::referenceScenario({"controller.kq=3"}); });
  EXPECT_NE(unknown.find("--set: controller.kq: unknown setting; allowed: object.shape,"), std::string::npos)
      << unknown;
  EXPECT_NE(unknown.find("controller.kp"), std::string::npos);
  const std::string range = errorOf([] { test::referenceScenario({"controller.kp=-1"}); });
  EXPECT_EQ(range, "--set: controller.kp: expected a number from 0 to 1e+09 (1/s^2), got '-1'");
  const std::string type = errorOf([] { test::referenceScenario({"trajectory.period=soon"}); });
  EXPECT_NE(type.find("trajectory.period: expected a number"), std::string::npos) << type;
  const std::string choice = errorOf([] { test::referenceScenario({"grasp.type=glue"}); });
  EXPECT_EQ(choice, "--set: grasp.type: expected one of: friction, weld, got 'glue'");
  const std::string size = errorOf([] { test::referenceScenario({"trajectory.center=[0, 0]"}); });
  EXPECT_NE(size.find("trajectory.center: expected 3 numbers"), std::string::npos) << size;
  const std::string shape = errorOf([] { test::referenceScenario({"controller.kp"}); });
  EXPECT_NE(shape.find("expected key=value"), std::string::npos) << shape;
  const std::string nan = errorOf([] { test::referenceScenario({"controller.kv=.nan"}); });
  EXPECT_NE(nan.find("controller.kv: expected a number"), std::string::npos) << nan;
  const std::string integer = errorOf([] { test::referenceScenario({"stabilise.cycles=2.5"}); });
  EXPECT_NE(integer.find("stabilise.cycles: expected an integer"), std::string::npos) << integer;
  const std::string mode = errorOf([] { test::referenceScenario({"controller.internal_forces=best"}); });
  EXPECT_EQ(mode, "--set: controller.internal_forces: expected one of: fixed, optimal, got 'best'");
  const std::string margin = errorOf([] { test::referenceScenario({"controller.friction_margin=1.5"}); });
  EXPECT_NE(margin.find("controller.friction_margin: expected a number from 0.05 to 1"), std::string::npos)
      << margin;
  const std::string arms = errorOf([] { test::referenceScenario({"errors.arm_mass=[0.9, 1, 1]"}); });
  EXPECT_NE(arms.find("errors.arm_mass: expected a factor from 0.1 to 10 or a list of 2 of them, one per arm"),
            std::string::npos)
      << arms;
  const std::string push = errorOf([] { test::referenceScenario({"disturbance.push.force=[1, 2]"}); });
  EXPECT_NE(push.find("disturbance.push.force: expected 3 numbers"), std::string::npos) << push;
  const std::string feedback = errorOf([] { test::referenceScenario({"controller.internal_feedback=yes"}); });
  EXPECT_EQ(feedback, "--set: controller.internal_feedback: expected one of: true, false, got 'yes'");
  const std::string noise = errorOf([] { test::referenceScenario({"sensors.ft_noise=[0.5, -1]"}); });
  EXPECT_NE(noise.find("sensors.ft_noise: expected a number from 0 to 100 or a list of 2 of them"),
            std::string::npos)
      << noise;
  const std::string gain = errorOf([] { test::referenceScenario({"controller.feedback_ki=-2"}); });
  EXPECT_NE(gain.find("controller.feedback_ki: expected a number from 0 to 10000"), std::string::npos)
      << gain;
  const std::string observer =
      errorOf([] { test::referenceScenario({"controller.disturbance_observer=on"}); });
  EXPECT_EQ(observer, "--set: controller.disturbance_observer: expected one of: true, false, got 'on'");
  const std::string bandwidth = errorOf([] { test::referenceScenario({"controller.observer_gain=0"}); });
  EXPECT_NE(bandwidth.find("controller.observer_gain: expected a number from 0.1 to 10000"),
            std::string::npos)
      << bandwidth;
  // A name the file system refuses is a missing file, not a crash (found by fuzz_setting).
  const std::string long_name = errorOf([] { test::referenceScenario({"arms.robot1.model=" + std::string(300, 'x')}); });
  EXPECT_NE(long_name.find("arms.robot1.model: no such file"), std::string::npos) << long_name;
  EXPECT_LT(long_name.size(), 400u) << "one line, the name cut short";
  const std::string site = errorOf([] { test::referenceScenario({"arms.robot1.wrist_site=[1]"}); });
  EXPECT_NE(site.find("arms.robot1.wrist_site: expected a name in the arm's model, or none"),
            std::string::npos)
      << site;
}

TEST(Scenario, BadObjectPartsNameThePartAndTheField) {
  const std::string notList = errorOf([] { test::referenceScenario({"object.parts=3"}); });
  EXPECT_NE(notList.find("object.parts: expected a list of boxes"), std::string::npos) << notList;
  const std::string missing = errorOf([] { test::referenceScenario({"object.parts=[{position: [0, 0, 0]}]"}); });
  EXPECT_NE(missing.find("object.parts[1]: expected {position: [x, y, z], size: [x, y, z]}"), std::string::npos)
      << missing;
  const std::string size = errorOf(
      [] { test::referenceScenario({"object.parts=[{position: [0, 0, 0.1], size: [0.1, 0, 0.1]}]"}); });
  EXPECT_NE(size.find("object.parts[1].size: expected 3 numbers [x, y, z] (m, full extents), each from 0.001"),
            std::string::npos)
      << size;
  // Good ones: the controller's inertia is the whole's about its COM; a given inertia (the reference file's)
  // wins, but the parts still move the COM.
  const io::Scenario given =
      test::referenceScenario({"object.parts=[{position: [0, 0, 0.1], size: [0.1, 0.1, 0.05]}]"});
  ASSERT_EQ(given.cell.object.parts.size(), 1u);
  EXPECT_EQ(given.loop.object.I_C, Eigen::Matrix3d(Eigen::Vector3d(0.0012, 0.0012, 0.0022).asDiagonal()));
  EXPECT_GT(sim::objectMassProperties(given.cell.object).com.z(), 0.0);
  const io::Scenario solid =  // the three-PUMA table gives no inertia: a solid of its boxes
      io::loadScenario(test::sourcePath("scenarios/three_puma_table.yaml"),
                       {"object.parts=[{position: [0, 0, 0.1], size: [0.1, 0.1, 0.05]}]"});
  EXPECT_EQ(solid.loop.object.I_C, sim::objectMassProperties(solid.cell.object).I_C);
}

TEST(Scenario, BadFilesPointAtTheLine) {
  const std::string arms = test::twoPumaArms();
  const std::string unknown = test::writeTempFile("unknown.yaml", "controller:\n  kp: 30\n  kd: 4\n" + arms);
  EXPECT_NE(errorOf([&] { io::loadScenario(unknown, {}); }).find(":3: controller.kd: unknown setting"),
            std::string::npos);
  const std::string range = test::writeTempFile("range.yaml", "gripper:\n  force: -3\n" + arms);
  EXPECT_NE(errorOf([&] { io::loadScenario(range, {}); }).find(":2: gripper.force: expected a number from 0"),
            std::string::npos);
  const std::string broken = test::writeTempFile("broken.yaml", "controller: [kp: 30\n");
  EXPECT_NE(errorOf([&] { io::loadScenario(broken, {}); }).find("not valid YAML"), std::string::npos);
  EXPECT_NE(errorOf([&] { io::loadScenario("/nonexistent.yaml", {}); }).find("cannot read"),
            std::string::npos);
  // A file without its cell says what it lacks.
  const std::string empty = test::writeTempFile("empty.yaml", "");
  EXPECT_NE(errorOf([&] { io::loadScenario(empty, {}); }).find("expected a map of settings (arms, object"),
            std::string::npos);
}

}  // namespace

namespace {

TEST(Scenario, TheReferenceDocumentsEverySetting) {
  std::ifstream in(coopmanip::test::sourcePath("docs/scenarios.md"));
  const std::string readme((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(readme.empty());
  for (const coopmanip::io::ScenarioField& f : coopmanip::io::scenarioFields())
    EXPECT_NE(readme.find("`" + f.path + "`"), std::string::npos)
        << f.path << " is not in docs/scenarios.md's settings table";
}

}  // namespace
