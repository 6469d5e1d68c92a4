// `coopmanip scene`: the cell a scenario describes, and its world exported as one MJCF file that MuJoCo's own
// tools (Debian's libmujoco-samples) open unchanged.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "support/gantry_arm.hpp"
#include "support/run_command.hpp"

namespace {

using coopmanip::test::CommandResult;
using coopmanip::test::runCommand;
namespace fs = std::filesystem;

CommandResult coopmanip(const std::string& args) {
  return runCommand(std::string(COOPMANIP_BIN) + " " + args);
}

TEST(SceneCommand, ShowsTheCell) {
  const CommandResult r = coopmanip("scene");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("two_puma_box: 2 arms, friction grasp; the world has 18 bodies"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("robot2     7 joints (gripper last), base (0.15, 0.6, 0) m"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("object     box 0.35 x 0.35 x 0.05 m, 0.5 kg"), std::string::npos) << r.out;
}

TEST(SceneCommand, TheExportOpensInMujocosOwnTools) {
  for (const char* grasp : {"friction", "weld"}) {
    const std::string file =
        (fs::temp_directory_path() / (std::string("coopmanip_cell_") + grasp + ".xml")).string();
    fs::remove(file);
    const CommandResult r = coopmanip(std::string("scene --set grasp.type=") + grasp + " --export " + file);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("wrote " + file), std::string::npos);
    const CommandResult compiled = runCommand("mujoco-compile " + file + " " + file + ".mjb");
    EXPECT_EQ(compiled.exit_code, 0) << compiled.out << compiled.err;
    EXPECT_TRUE(fs::exists(file + ".mjb"));
    const CommandResult speed = runCommand("mujoco-testspeed " + file + " 200 1");
    EXPECT_EQ(speed.exit_code, 0) << speed.out << speed.err;
    EXPECT_NE(speed.out.find("Degrees of freedom   : 20"), std::string::npos) << speed.out;
  }
}

// A cell of three arms: shown and exported; `run` says in one line what carries two arms today.
TEST(SceneCommand, AThreeArmCellIsComposedAndRunSaysWhatItCannotCarryYet) {
  const std::string arm = coopmanip::test::writeTempFile("gantry.xml", coopmanip::test::kGantryArm);
  std::string text = "arms:\n";
  for (int i = 0; i < 3; ++i)
    text += "  - {name: g" + std::to_string(i + 1) + ", model: " + arm +
            ", gripper_joint: none, base: {position: [" + std::to_string(i) +
            ", 0, 0]}, initial_q_deg: [0, 0, 0, 0, 0, 0]}\n";
  const std::string file =
      coopmanip::test::writeTempFile("three_gantries.yaml", text + "grasp: {type: weld}\n");
  const CommandResult shown = coopmanip("scene " + file + " --export " + file + ".xml");
  ASSERT_EQ(shown.exit_code, 0) << shown.err;
  EXPECT_NE(shown.out.find("three_gantries: 3 arms, weld grasp"), std::string::npos) << shown.out;
  EXPECT_EQ(runCommand("mujoco-compile " + file + ".xml " + file + ".mjb").exit_code, 0);
  const CommandResult run = coopmanip("run --headless --duration 0.1 " + file);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("arms: 3 arms: the run's log, live page and Redis keys carry two arms today"),
            std::string::npos)
      << run.err;
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
}

TEST(SceneCommand, BadInputIsOneLineAndExit2) {
  for (const std::string& args : {std::string("scene --set arms.robot1.initial_q_deg=[1,2]"),
                                  std::string("scene --set arms.robot9.initial_gripper=0"),
                                  std::string("scene --export /nonexistent/folder/cell.xml")}) {
    const CommandResult r = coopmanip(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.out << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
  }
}

}  // namespace
