// `coopmanip scene`: the cell a scenario describes, and its world exported as one MJCF file that MuJoCo's own
// tools (Debian's libmujoco-samples) open unchanged.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "coopmanip/model/robot_model.hpp"
#include "support/cell_yaml.hpp"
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
    fs::remove(file + ".mjb");  // mujoco-compile asks before it overwrites, and without an answer does not
    const CommandResult compiled = runCommand("mujoco-compile " + file + " " + file + ".mjb");
    EXPECT_EQ(compiled.exit_code, 0) << compiled.out << compiled.err;
    EXPECT_NE(compiled.out.find("Done"), std::string::npos) << compiled.out << compiled.err;
    EXPECT_TRUE(fs::exists(file + ".mjb"));
    const CommandResult speed = runCommand("mujoco-testspeed " + file + " 200 1");
    EXPECT_EQ(speed.exit_code, 0) << speed.out << speed.err;
    EXPECT_NE(speed.out.find("Degrees of freedom   : 20"), std::string::npos) << speed.out;
  }
}

// The redundant and mixed cells compose into one standalone file MuJoCo's own tools open: three Pandas (7 arm
// joints and 2 fingers each, plus the table's 6), two PUMAs with two Pandas (7 + 7 + 9 + 9 + 6) and eight
// Pandas (8 x 9 + 6).
TEST(SceneCommand, TheRedundantCellsExportAndOpenInMujocosOwnTools) {
  for (const auto& [cell, dof] :
       {std::pair{"three_panda_table", 33}, std::pair{"four_arm_panel", 38}, std::pair{"eight_panda_table", 78}}) {
    const std::string file = (fs::temp_directory_path() / (std::string("coopmanip_") + cell + ".xml")).string();
    fs::remove(file);
    fs::remove(file + ".mjb");
    const CommandResult r =
        coopmanip("scene " + coopmanip::test::sourcePath(std::string("scenarios/") + cell + ".yaml") +
                  " --export " + file);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const CommandResult compiled = runCommand("mujoco-compile " + file + " " + file + ".mjb");
    EXPECT_NE(compiled.out.find("Done"), std::string::npos) << cell << ": " << compiled.out << compiled.err;
    const CommandResult speed = runCommand("mujoco-testspeed " + file + " 200 1");
    EXPECT_EQ(speed.exit_code, 0) << speed.out << speed.err;
    EXPECT_NE(speed.out.find("Degrees of freedom   : " + std::to_string(dof)), std::string::npos)
        << cell << ": " << speed.out;
  }
}

// The gantry cell of three arms (tests/support/gantry_cell.hpp) as a scenario file.
std::string threeGantries() {
  const std::string arm = coopmanip::test::writeTempFile("gantry.xml", coopmanip::test::kGantryArm);
  std::string text = "arms:\n";
  for (int i = 0; i < 3; ++i) {
    const double a = 2.0 * M_PI * i / 3.0;
    text += "  - {name: g" + std::to_string(i + 1) + ", model: " + arm +
            ", gripper_joint: none, base: {position: [" + std::to_string(0.6 * std::cos(a)) + ", " +
            std::to_string(0.6 * std::sin(a)) + ", 0], rpy_deg: [0, 0, " +
            std::to_string(std::fmod(120.0 * i + 180.0, 360.0)) + "]}, initial_q_deg: [0, 0, 0, 0, 0, 0]}\n";
  }
  text += "object: {shape: cylinder, size: [0.3, 0.3, 0.1], position: [0, 0, 0.4]}\ngrasp: {type: weld}\n";
  text += "controller: {internal_tension: -10}\n";
  return coopmanip::test::writeTempFile("three_gantries.yaml", text);
}

// A cell of three arms: shown, exported, and run headless with its log, summary and plots per arm and member.
TEST(SceneCommand, AThreeArmCellIsComposedAndRunsHeadless) {
  const std::string file = threeGantries();
  const CommandResult shown = coopmanip("scene " + file + " --export " + file + ".xml");
  ASSERT_EQ(shown.exit_code, 0) << shown.err;
  EXPECT_NE(shown.out.find("three_gantries: 3 arms, weld grasp"), std::string::npos) << shown.out;
  fs::remove(file + ".mjb");
  const CommandResult compiled = runCommand("mujoco-compile " + file + ".xml " + file + ".mjb");
  EXPECT_EQ(compiled.exit_code, 0);
  EXPECT_TRUE(fs::exists(file + ".mjb")) << compiled.out << compiled.err;

  const std::string out = (fs::temp_directory_path() / "coopmanip_three_gantries").string();
  fs::remove_all(out);
  const CommandResult run = coopmanip("run --headless --duration 3 --plots --out " + out + " " + file);
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  std::ifstream log(out + "/log.csv");
  std::string header;
  std::getline(log, header);
  for (const char* column : {"g3_z", "tension_cmd_3", "tension_meas_1", "moment_meas_9", "tau3_6", "q2_6"})
    EXPECT_NE(header.find(std::string(",") + column), std::string::npos) << column;
  std::ifstream in(out + "/summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["arms"], nlohmann::json({"g1", "g2", "g3"}));
  EXPECT_EQ(j["members"], nlohmann::json::parse("[[1, 2], [1, 3], [2, 3]]"));
  ASSERT_EQ(j["member_tensions"].size(), 3u);
  for (const auto& m : j["member_tensions"]) EXPECT_NEAR(m["meas_mean_N"].get<double>(), -10.0, 0.5) << m;
  EXPECT_LE(j["tension_error_max_N"].get<double>(), 0.5);
  EXPECT_LE(j["tracking_rms_m"].get<double>(), 1e-3);
  EXPECT_TRUE(j["safety_events"].empty()) << j["safety_events"];
  for (const char* png : {"arm_torques_g1.png", "arm_torques_g3.png", "internal_tension.png", "grasp_friction_use.png"})
    EXPECT_GT(fs::file_size(out + "/" + png), 1000u) << png;
}

// The exported world carries the cell at its initial pose (given or solved) as its keyframe `initial`.
TEST(SceneCommand, TheExportKeepsTheCellsPoseAsAKeyframe) {
  const std::string file = (fs::temp_directory_path() / "coopmanip_keyed_cell.xml").string();
  const std::string tray = coopmanip::test::sourcePath("scenarios/two_panda_tray.yaml");
  for (const std::string& scenario : {std::string(), tray}) {
    fs::remove(file);
    const CommandResult r = coopmanip("scene " + scenario + " --export " + file);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    char error[1000] = "";
    mjModel* m = mj_loadXML(file.c_str(), nullptr, error, sizeof error);
    ASSERT_NE(m, nullptr) << error;
    ASSERT_EQ(m->nkey, 1);
    EXPECT_STREQ(mj_id2name(m, mjOBJ_KEY, 0), "initial");
    mjData* d = mj_makeData(m);
    mj_resetDataKeyframe(m, d, 0);
    mj_forward(m, d);
    if (scenario.empty()) {  // the homework's angles: robot1's shoulder at 90 deg
      EXPECT_NEAR(d->qpos[0], M_PI / 2, 1e-12);
    } else {  // solved: the hands on the tray's ends, the tray between them at 0.7 m
      const int left = mj_name2id(m, mjOBJ_SITE, "left_grasp"), right = mj_name2id(m, mjOBJ_SITE, "right_grasp");
      EXPECT_NEAR(d->site_xpos[3 * left + 1], -0.18, 1e-6);
      EXPECT_NEAR(d->site_xpos[3 * right + 1], 0.18, 1e-6);
      EXPECT_NEAR(d->site_xpos[3 * left + 2], 0.7, 1e-6);
    }
    mj_deleteData(d);
    mj_deleteModel(m);
  }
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
