// `coopmanip check` and the check `coopmanip run` makes first: the reference cells feasible, an infeasible task
// one line per failure naming the arm, the time and the limit with exit 2, its JSON, and run.check=strict
// refusing to simulate it.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/cell_yaml.hpp"
#include "support/run_command.hpp"

namespace {

using coopmanip::test::CommandResult;
using coopmanip::test::runCommand;

CommandResult coopmanip(const std::string& args) { return runCommand(std::string(COOPMANIP_BIN) + " " + args); }

TEST(CheckCommand, TheReferenceCellsAreFeasible) {
  for (const char* cell :
       {"two_puma_box", "two_panda_tray", "three_panda_table", "four_arm_panel", "eight_panda_table"}) {
    const CommandResult r = coopmanip("check " + coopmanip::test::sourcePath(std::string("scenarios/") + cell + ".yaml"));
    EXPECT_EQ(r.exit_code, 0) << cell << ": " << r.out << r.err;
    EXPECT_NE(r.out.find(std::string(cell) + ": feasible: "), std::string::npos) << r.out;
  }
}

TEST(CheckCommand, AnInfeasibleTaskSaysWhoWhenAndWhichLimit) {
  // The box lifted 1.4 m, past where the PUMAs reach; then 160 times heavier.
  const CommandResult far = coopmanip("check --set trajectory.type=point_to_point --set trajectory.target=[0,0,1.8]");
  EXPECT_EQ(far.exit_code, 2) << far.out << far.err;
  EXPECT_NE(far.out.find("robot1: out of reach by "), std::string::npos) << far.out;
  EXPECT_NE(far.out.find(" mm at t = "), std::string::npos) << far.out;
  EXPECT_NE(far.out.find("two_puma_box: not feasible: "), std::string::npos) << far.out;
  const CommandResult heavy = coopmanip("check --set object.mass=80");
  EXPECT_EQ(heavy.exit_code, 2) << heavy.out << heavy.err;
  EXPECT_NE(heavy.out.find("robot1 joint 5: "), std::string::npos) << heavy.out;
  EXPECT_NE(heavy.out.find(" N m predicted at t = "), std::string::npos) << heavy.out;
  EXPECT_NE(heavy.out.find(", limit 20.1"), std::string::npos) << heavy.out;
  // The tray raised 40 deg at one end: a Panda's wrist runs into its range and its links into each other.
  const CommandResult tilted = coopmanip(
      "check " + coopmanip::test::sourcePath("scenarios/two_panda_tray.yaml") +
      " --set 'trajectory.waypoints=[{t: 0, position: [0, 0, 0.7]}, {t: 4, position: [0, 0, 0.7], rpy_deg: [40, 0, 0]}]'");
  EXPECT_EQ(tilted.exit_code, 2) << tilted.out << tilted.err;
  EXPECT_NE(tilted.out.find("left joint 5 (joint5): "), std::string::npos) << tilted.out;
  EXPECT_NE(tilted.out.find(" deg from its limit at t = "), std::string::npos) << tilted.out;
  EXPECT_NE(tilted.out.find("left: collides with itself (left_link1_capsule touches left_link3_capsule"), std::string::npos)
      << tilted.out;
}

TEST(CheckCommand, JsonHasEveryArmsFiguresAndTheFailures) {
  const CommandResult ok = coopmanip("check --json");
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  const auto j = nlohmann::json::parse(ok.out);
  EXPECT_TRUE(j["feasible"].get<bool>());
  EXPECT_EQ(j["samples"], 301) << "the sine's 3 s period at 100 Hz: the rest of the 10 s repeats it";
  ASSERT_EQ(j["arms"].size(), 2u);
  EXPECT_EQ(j["arms"][0]["name"], "robot1");
  EXPECT_GT(j["arms"][0]["manipulability"].get<double>(), 0.05);
  EXPECT_LT(j["arms"][0]["reach_error_mm"].get<double>(), 1e-3);
  EXPECT_GT(j["arms"][0]["torque_ratio"].get<double>(), 0.05);
  EXPECT_LT(j["arms"][0]["torque_ratio"].get<double>(), 1.0);
  EXPECT_TRUE(j["failures"].empty());
  const CommandResult bad = coopmanip("check --json --set object.mass=80");
  EXPECT_EQ(bad.exit_code, 2);
  const auto b = nlohmann::json::parse(bad.out);
  EXPECT_FALSE(b["feasible"].get<bool>());
  ASSERT_FALSE(b["failures"].empty());
  EXPECT_EQ(b["failures"][0]["arm"], "robot1");
}

TEST(CheckCommand, RunChecksFirstAndStrictRefusesAnInfeasibleTask) {
  const CommandResult warned = coopmanip("run --headless --duration 0.05 --set object.mass=80 --out " +
                                         coopmanip::test::writeTempFile("unused", "") + "_warned");
  EXPECT_NE(warned.out.find("check: not feasible: "), std::string::npos) << warned.out;
  EXPECT_NE(warned.out.find("results: "), std::string::npos) << "warn: it still runs; " << warned.out;
  const CommandResult strict = coopmanip("run --headless --duration 0.05 --set object.mass=80 --set run.check=strict");
  EXPECT_EQ(strict.exit_code, 2);
  EXPECT_NE(strict.err.find("robot1 joint 5: "), std::string::npos) << strict.err;
  EXPECT_NE(strict.err.find("run.check: strict: the task is not feasible; not run"), std::string::npos) << strict.err;
  EXPECT_EQ(strict.out.find("results: "), std::string::npos) << strict.out;
  const CommandResult off = coopmanip("run --headless --duration 0.05 --set run.check=off --out " +
                                      coopmanip::test::writeTempFile("unused_off", "") + "_off");
  EXPECT_EQ(off.out.find("check: "), std::string::npos) << off.out;
}

}  // namespace
