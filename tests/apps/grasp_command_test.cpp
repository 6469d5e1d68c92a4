// Runs the real `coopmanip` binary on files, as a user would, and reads back what it prints.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "support/run_command.hpp"

namespace {

using coopmanip::test::CommandResult;
using coopmanip::test::runCommand;
using coopmanip::test::writeTempFile;

CommandResult coopmanip(const std::string& args) { return runCommand(std::string(COOPMANIP_BIN) + " " + args); }

const std::string kExample = std::string(COOPMANIP_SOURCE_DIR) + "/examples/three_person_table.yaml";

TEST(GraspCommand, TableExampleText) {
  const CommandResult r = coopmanip("grasp " + kExample);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_NE(r.out.find("W_f (6×9)"), std::string::npos);
  EXPECT_NE(r.out.find("alice"), std::string::npos);
  EXPECT_NE(r.out.find("redundant"), std::string::npos);
}

TEST(GraspCommand, TableExampleJsonParsesBackAndAnswersTheHomework) {
  const CommandResult r = coopmanip("grasp " + kExample + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["n"], 3);
  ASSERT_EQ(j["G"].size(), 18u);
  // Resultant: 100 N up, nothing else; every member in 5 N compression; no internal moments.
  const std::array<double, 3> force{0, 0, 100};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(j["resultant"]["force"][k].get<double>(), force[k], 1e-9);
    EXPECT_NEAR(j["resultant"]["moment"][k].get<double>(), 0.0, 1e-9);
    EXPECT_NEAR(j["internal"]["tensions"][k].get<double>(), -5.0, 1e-9);
  }
  for (const auto& tau : j["internal"]["moments"]) EXPECT_NEAR(tau.get<double>(), 0.0, 1e-12);
  // G [f; m] reproduces the request: the JSON is self-consistent.
  std::vector<double> fm;
  for (const auto& w : j["wrenches"])
    for (int k = 0; k < 3; ++k) fm.push_back(w["force"][k]);
  for (const auto& w : j["wrenches"])
    for (int k = 0; k < 3; ++k) fm.push_back(w["moment"][k]);
  const std::array<double, 18> want{0, 0, 100, 0, 0, 0, -5, -5, -5, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  for (int row = 0; row < 18; ++row) {
    double v = 0;
    for (int col = 0; col < 18; ++col) v += j["G"][row][col].get<double>() * fm[col];
    EXPECT_NEAR(v, want[row], 1e-9) << "row " << row;
  }
  EXPECT_EQ(j["mobility"]["total"], 21);
  EXPECT_EQ(j["mobility"]["object"], 6);
  EXPECT_EQ(j["mobility"]["internal"], 12);
  EXPECT_EQ(j["mobility"]["redundant"], 3);
}

// The reference scene's two-gripper grasp: 15 N squeeze, the box's weight, no internal moments.
TEST(GraspCommand, TwoGraspBoxExample) {
  const CommandResult r = coopmanip("grasp --json " + std::string(COOPMANIP_SOURCE_DIR) + "/examples/two_grasp_box.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["internal"]["tensions"][0].get<double>(), -15.0, 1e-9);
  ASSERT_EQ(j["internal"]["moments"].size(), 5u);
  for (const auto& tau : j["internal"]["moments"]) EXPECT_NEAR(tau.get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(j["wrenches"][0]["force"][2].get<double>() + j["wrenches"][1]["force"][2].get<double>(), 4.9, 1e-9);
  EXPECT_EQ(j["G"].size(), 12u);
  EXPECT_EQ(j["mobility"]["redundant"], 0);
}

TEST(GraspCommand, ManyGraspsJson) {
  std::string yaml = "grasps:\n";
  for (int i = 0; i < 12; ++i)
    yaml += "  - {position: [" + std::to_string(std::cos(i) * (1 + 0.1 * i)) + ", " + std::to_string(std::sin(i)) +
            ", " + std::to_string(0.1 * i * i - 0.5 * i) + "]}\n";
  yaml += "resultant: {force: [1, 2, 3], moment: [0.1, 0.2, 0.3]}\ninternal: {tensions: -1}\n";
  const CommandResult r = coopmanip("grasp --json " + writeTempFile("twelve.yaml", yaml));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["members"].size(), 30u);
  for (const auto& t : j["internal"]["tensions"]) EXPECT_NEAR(t.get<double>(), -1.0, 1e-9);
}

// Bad input: exit code 2, one line on stderr naming the field, nothing on stdout.
struct Bad {
  const char* name;
  const char* yaml;
  const char* expected;
};

class GraspCommandRejects : public ::testing::TestWithParam<Bad> {};

TEST_P(GraspCommandRejects, ExitTwoWithOneLine) {
  const CommandResult r = coopmanip("grasp " + writeTempFile(std::string(GetParam().name) + ".yaml", GetParam().yaml));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_NE(r.err.find(GetParam().expected), std::string::npos) << r.err;
}

INSTANTIATE_TEST_SUITE_P(
    Files, GraspCommandRejects,
    ::testing::Values(
        Bad{"unknown_key", "grasps: [{position: [0, 0, 0]}, {position: [1, 0, 0]}]\ngrasp_count: 2\n",
            "grasp_count: unknown key"},
        Bad{"short_vector", "grasps: [{position: [0, 0]}, {position: [1, 0, 0]}]\n",
            "grasps[1].position: expected 3 numbers"},
        Bad{"no_grasps", "resultant: {force: [0, 0, 1]}\n", "grasps: missing"},
        Bad{"tensions", "grasps: [{position: [0, 0, 0]}, {position: [1, 0, 0]}]\ninternal: {tensions: [1, 2]}\n",
            "internal.tensions: expected 1 numbers"},
        Bad{"moments", "grasps: [{position: [0, 0, 0]}, {position: [1, 0, 0]}, {position: [0, 1, 0]}]\n"
                       "internal: {moments: [0, 0, 0]}\n",
            "internal.moments: expected 9 numbers"},
        Bad{"collinear", "grasps: [{name: a, position: [0, 0, 0]}, {name: b, position: [1, 1, 0]},"
                         " {name: c, position: [2, 2, 0]}]\n",
            "grasps: grasps 1, 2 and 3 are collinear: the virtual linkage cannot brace them [a, b, c]"},
        Bad{"coplanar", "grasps: [{position: [0, 0, 0]}, {position: [1, 0, 0]}, {position: [0, 1, 0]},"
                        " {position: [1, 1, 0]}]\n",
            "grasps 1, 2, 3 and 4 are coplanar"},
        Bad{"coincident", "grasps: [{position: [0, 0, 0]}, {position: [0, 0, 0]}]\n", "grasps 1 and 2 coincide"},
        Bad{"z_on_line", "grasps: [{position: [0, 0, 0], z_axis: [1, 0, 0]}, {position: [1, 0, 0], z_axis: [0, 0, 1]}]\n",
            "grasp 1: z_axis is along the grasp line"},
        Bad{"members_dup", "grasps: [{position: [0, 0, 0]}, {position: [1, 0, 0]}, {position: [0, 1, 0]}]\n"
                           "members: [[1, 2], [2, 1], [2, 3]]\n",
            "members: grasps 1 and 2 are joined twice"},
        Bad{"yaml_syntax", "grasps: [{position: [0, 0, 0]}\n", "not valid YAML"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(GraspCommand, CommandLineErrorsExitTwo) {
  EXPECT_EQ(coopmanip("").exit_code, 2);
  EXPECT_EQ(coopmanip("grasp").exit_code, 2);
  EXPECT_EQ(coopmanip("grasp --bogus " + kExample).exit_code, 2);
  const CommandResult missing = coopmanip("grasp /nonexistent.yaml");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("/nonexistent.yaml: cannot read the file"), std::string::npos);
  EXPECT_EQ(coopmanip("--help").exit_code, 0);
}

}  // namespace
