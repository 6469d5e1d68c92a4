// Scenario files and --set overrides: the default file is the homework's setup, every documented path can be
// set, and bad input is one clear line naming the field and what was expected.

#include "io/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "io/input_error.hpp"
#include "support/reference_scene.hpp"
#include "support/run_command.hpp"

namespace {

using namespace coopmanip;

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Scenario, TheDefaultFileIsTheHomeworksSetup) {
  const io::Scenario s = test::referenceScenario();
  EXPECT_EQ(s.name, "two_puma_box");
  EXPECT_DOUBLE_EQ(s.duration, 10.0);
  EXPECT_DOUBLE_EQ(s.loop.gains.kp, 30.0);
  EXPECT_DOUBLE_EQ(s.loop.gains.kv, 10.0);
  EXPECT_DOUBLE_EQ(s.loop.gains.gripper_force, 15.0);
  EXPECT_DOUBLE_EQ(s.setpoint.internal_tension, -15.0);
  EXPECT_EQ(s.setpoint.trajectory.type, control::TrajectoryType::kSine);
  EXPECT_DOUBLE_EQ(s.setpoint.trajectory.amplitude, 0.15);
  EXPECT_DOUBLE_EQ(s.setpoint.trajectory.period, 3.0);
  EXPECT_EQ(s.loop.world.grasp, sim::GraspType::kFriction);
  EXPECT_NEAR(s.loop.q0[0][2], 212.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(s.loop.q0[1][1], 202.5 * M_PI / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.loop.safety.torque_limit, 200.0);
  // The file's values equal the built-in defaults: a scenario that leaves a key out gets the same setup.
  const io::Scenario built_in = io::defaultScenario(test::sourcePath("models"));
  EXPECT_DOUBLE_EQ(built_in.loop.gains.kp, s.loop.gains.kp);
  EXPECT_DOUBLE_EQ(built_in.setpoint.internal_tension, s.setpoint.internal_tension);
  EXPECT_TRUE(Eigen::VectorXd(built_in.loop.q0[0]).isApprox(Eigen::VectorXd(s.loop.q0[0])));
}

TEST(Scenario, TheIssuesPathsCanAllBeSet) {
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
  EXPECT_DOUBLE_EQ(s.setpoint.internal_tension, -12.0);
  EXPECT_DOUBLE_EQ(s.setpoint.internal_moments[4], -0.1);
  EXPECT_DOUBLE_EQ(s.loop.gains.gripper_force, 20.0);
  EXPECT_DOUBLE_EQ(*s.loop.world.object_mass, 0.6);
  EXPECT_DOUBLE_EQ(s.loop.object.mass, 0.6);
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

TEST(Scenario, BadSetValuesNameTheFieldAndWhatIsAllowed) {
  const std::string unknown = errorOf([] { test::referenceScenario({"controller.kq=3"}); });
  EXPECT_NE(unknown.find("--set: controller.kq: unknown setting; allowed: scene,"), std::string::npos)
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
}

TEST(Scenario, BadFilesPointAtTheLine) {
  const std::string models = test::sourcePath("models");
  const std::string unknown = test::writeTempFile("unknown.yaml", "controller:\n  kp: 30\n  kd: 4\n");
  EXPECT_NE(
      errorOf([&] { io::loadScenario(unknown, {}, models); }).find(":3: controller.kd: unknown setting"),
      std::string::npos);
  const std::string range = test::writeTempFile("range.yaml", "gripper:\n  force: -3\n");
  EXPECT_NE(errorOf([&] {
              io::loadScenario(range, {}, models);
            }).find(":2: gripper.force: expected a number from 0"),
            std::string::npos);
  const std::string broken = test::writeTempFile("broken.yaml", "controller: [kp: 30\n");
  EXPECT_NE(errorOf([&] { io::loadScenario(broken, {}, models); }).find("not valid YAML"), std::string::npos);
  const std::string missing_scene = test::writeTempFile("scene.yaml", "scene: nowhere.xml\n");
  EXPECT_NE(errorOf([&] { io::loadScenario(missing_scene, {}, models); }).find("scene: no such file"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { io::loadScenario("/nonexistent.yaml", {}, models); }).find("cannot read"),
            std::string::npos);
  // An empty file is the default scenario.
  const std::string empty = test::writeTempFile("empty.yaml", "");
  EXPECT_DOUBLE_EQ(io::loadScenario(empty, {}, models).loop.gains.kp, 30.0);
}

}  // namespace

namespace {

TEST(Scenario, TheReadmeDocumentsEverySetting) {
  std::ifstream in(coopmanip::test::sourcePath("README.md"));
  const std::string readme((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(readme.empty());
  for (const coopmanip::io::ScenarioField& f : coopmanip::io::scenarioFields())
    EXPECT_NE(readme.find("`" + f.path + "`"), std::string::npos)
        << f.path << " is not in README's settings table";
}

}  // namespace
