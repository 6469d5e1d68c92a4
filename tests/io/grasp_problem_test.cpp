#include "io/grasp_problem.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <typeinfo>

#include "coopmanip/grasp/grasp_error.hpp"
#include "io/grasp_report.hpp"
#include "io/input_error.hpp"

namespace coopmanip::io {
namespace {

const char* kTable = R"(
reference: [0, 0, 0]
grasps:
  - {name: alice, position: [1.0, 0.0, 0.0], arm_dof: 7}
  - {name: bob, position: [-1.0, 0.5, 0.0], arm_dof: 7}
  - {name: carol, position: [-1.0, -0.5, 0.0], arm_dof: 7}
members: [[1, 2], [1, 3], [3, 2]]
resultant: {force: [0, 0, 100], moment: [0, 0, 0]}
internal: {tensions: [-5, -5, -5], moments: [0, 0, 0, 0, 0, 0, 0, 0, 0]}
)";

TEST(GraspProblem, ParsesTheSchema) {
  const GraspProblem p = parseGraspProblem(kTable, "table.yaml");
  EXPECT_EQ(p.names, (std::vector<std::string>{"alice", "bob", "carol"}));
  EXPECT_EQ(p.layout.p_W.col(1), Eigen::Vector3d(-1.0, 0.5, 0.0));
  EXPECT_EQ(p.layout.p_WO, Eigen::Vector3d::Zero());
  ASSERT_TRUE(p.layout.members.has_value());
  EXPECT_EQ(p.layout.members->col(2), Eigen::Vector2i(2, 1));  // 1-based in, 0-based out; order kept
  EXPECT_EQ(p.arm_dof, (std::vector<int>{7, 7, 7}));
  EXPECT_EQ(p.resultant(2), 100.0);
  EXPECT_EQ(p.tensions, Eigen::Vector3d::Constant(-5.0));
  EXPECT_EQ(p.internal_moments.size(), 9);
}

TEST(GraspProblem, Defaults) {
  const GraspProblem p = parseGraspProblem(R"(
grasps:
  - position: [0, -0.16, 0.4]
  - position: [0, 0.17, 0.4]
)", "two.yaml");
  EXPECT_EQ(p.names, (std::vector<std::string>{"grasp1", "grasp2"}));
  EXPECT_FALSE(p.layout.p_WO.has_value());
  EXPECT_FALSE(p.layout.members.has_value());
  EXPECT_FALSE(p.layout.z_W.has_value());
  EXPECT_TRUE(p.resultant.isZero());
  EXPECT_EQ(p.tensions.size(), 1);
  EXPECT_EQ(p.internal_moments.size(), 5);
  EXPECT_TRUE(p.arm_dof.empty());
}

TEST(GraspProblem, ScalarTensionAppliesToEveryMember) {
  const GraspProblem p = parseGraspProblem(R"(
grasps: [{position: [0, 0, 0]}, {position: [1, 0, 0]}, {position: [0, 1, 0]}, {position: [0, 0, 1]}]
internal: {tensions: -2}
)", "four.yaml");
  EXPECT_EQ(p.tensions, Eigen::VectorXd::Constant(6, -2.0));
}

// Each bad input names its field (and line) in one line.
struct BadCase {
  const char* name;
  const char* yaml;
  const char* expected;  // a part of the message
};

class GraspProblemRejects : public ::testing::TestWithParam<BadCase> {};

TEST_P(GraspProblemRejects, NamesTheField) {
  try {
    parseGraspProblem(GetParam().yaml, "bad.yaml");
    FAIL() << "accepted:\n" << GetParam().yaml;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(GetParam().expected), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_EQ(message.rfind("bad.yaml", 0), 0u) << message;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Inputs, GraspProblemRejects,
    ::testing::Values(
        BadCase{"empty", "", "expected a map with 'grasps'"},
        BadCase{"unknown_top_key", "grasps: [{position: [0, 0, 0]}, {position: [1, 0, 0]}]\nfoo: 1\n", "bad.yaml:2: foo: unknown key"},
        BadCase{"missing_grasps", "reference: [0, 0, 0]\n", "grasps: missing"},
        BadCase{"one_grasp", "grasps: [{position: [0, 0, 0]}]\n", "grasps: expected a list of at least 2 grasps"},
        BadCase{"unknown_grasp_key", "grasps:\n  - {position: [0, 0, 0]}\n  - {postion: [1, 0, 0]}\n",
                "bad.yaml:3: grasps[2].postion: unknown key (expected one of: name, position, z_axis, arm_dof)"},
        BadCase{"short_position", "grasps:\n  - {position: [0, 0, 0]}\n  - {position: [1, 0]}\n",
                "bad.yaml:3: grasps[2].position: expected 3 numbers [x, y, z], got 2"},
        BadCase{"not_a_number", "grasps: [{position: [0, 0, x]}, {position: [1, 0, 0]}]\n",
                "grasps[1].position[3]: expected a number, got 'x'"},
        BadCase{"nan", "grasps: [{position: [0, 0, .nan]}, {position: [1, 0, 0]}]\n", "expected a finite number"},
        BadCase{"few_dof", "grasps: [{position: [0, 0, 0], arm_dof: 5}, {position: [1, 0, 0], arm_dof: 6}]\n",
                "grasps[1].arm_dof: expected an integer from 6 to 1000"},
        BadCase{"fractional_dof", "grasps: [{position: [0, 0, 0], arm_dof: 6.5}, {position: [1, 0, 0], arm_dof: 6}]\n",
                "grasps[1].arm_dof: expected an integer from 6 to 1000, got '6.5'"},
        BadCase{"partial_dof", "grasps: [{position: [0, 0, 0], arm_dof: 7}, {position: [1, 0, 0]}]\n",
                "arm_dof given for 1 of 2 grasps"},
        BadCase{"partial_z", "grasps: [{position: [0, 0, 0], z_axis: [0, 0, 1]}, {position: [1, 0, 0]}]\n",
                "z_axis given for 1 of 2 grasps"},
        BadCase{"zero_z", "grasps: [{position: [0, 0, 0], z_axis: [0, 0, 0]}, {position: [1, 0, 0], z_axis: [0, 0, 1]}]\n",
                "grasps[1].z_axis: expected a nonzero direction"},
        BadCase{"member_count", "grasps: [{position: [0, 0, 0]}, {position: [1, 0, 0]}, {position: [0, 1, 0]}]\n"
                "members: [[1, 2], [1, 3]]\n",
                "members: expected a list of 3N - 6 = 3 for 3 grasps pairs"},
        BadCase{"member_range", "grasps: [{position: [0, 0, 0]}, {position: [1, 0, 0]}, {position: [0, 1, 0]}]\n"
                "members: [[1, 2], [1, 3], [2, 4]]\n",
                "members[3]: expected grasp numbers from 1 to 3, got 4"},
        BadCase{"tension_count", "grasps: [{position: [0, 0, 0]}, {position: [1, 0, 0]}, {position: [0, 1, 0]}]\n"
                "internal: {tensions: [1, 2]}\n",
                "internal.tensions: expected 3 numbers (one per member"},
        BadCase{"moment_count", "grasps: [{position: [0, 0, 0]}, {position: [1, 0, 0]}]\ninternal: {moments: [0, 0, 0, 0, 0, 0]}\n",
                "internal.moments: expected 5 numbers (5 for 2 grasps), got 6"},
        BadCase{"unknown_resultant_key", "grasps: [{position: [0, 0, 0]}, {position: [1, 0, 0]}]\nresultant: {force: [0, 0, 1], torque: 1}\n",
                "resultant.torque: unknown key (expected one of: force, moment)"},
        BadCase{"yaml_syntax", "grasps: [{position: [0, 0, 0]}, {position: [1, 0, 0]}\n", "not valid YAML"},
        // Found by fuzz_grasp_problem: a name that is not UTF-8 made --json throw from the JSON writer.
        BadCase{"name_not_utf8", "grasps: [{name: a\x8a, position: [0, 0, 0]}, {position: [1, 0, 0]}]\n",
                "grasps[1].name: expected a name of 1 to 64 characters of UTF-8 text"},
        BadCase{"name_control", "grasps: [{name: \"a\\tb\", position: [0, 0, 0]}, {position: [1, 0, 0]}]\n",
                "grasps[1].name: expected a name of 1 to 64 characters of UTF-8 text"},
        BadCase{"name_c1_control", "grasps: [{name: \"a\\x8a\", position: [0, 0, 0]}, {position: [1, 0, 0]}]\n",
                "grasps[1].name: expected a name of 1 to 64 characters of UTF-8 text"}));

TEST(GraspProblem, UnreadableFile) {
  EXPECT_THROW(loadGraspProblem("/nonexistent/file.yaml"), InputError);
}

}  // namespace
}  // namespace coopmanip::io

namespace coopmanip::io {
namespace {

// Mangled files (characters dropped, doubled, swapped for YAML punctuation or digits) are either accepted or
// rejected with an InputError or a GraspError: no other exception, no crash, no NaN in what is accepted.
TEST(GraspProblem, MangledFilesNeverEscapeAsOtherErrors) {
  const std::string base = kTable;
  std::mt19937_64 rng(99);
  const std::string alphabet = "[]{}:,-#'\" \n0123456789.e+xyzNaN";
  int accepted = 0, rejected = 0;
  for (int c = 0; c < 3000; ++c) {
    std::string text = base;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = rng() % text.size();
      switch (rng() % 3) {
        case 0: text.erase(at, 1 + rng() % 3); break;
        case 1: text.insert(at, 1, alphabet[rng() % alphabet.size()]); break;
        default: text[at] = alphabet[rng() % alphabet.size()]; break;
      }
    }
    try {
      const GraspProblem p = parseGraspProblem(text, "mangled.yaml");
      const GraspAnalysis a = analyse(p);
      ASSERT_TRUE(a.f_W.allFinite() && a.m_W.allFinite()) << text;
      ++accepted;
    } catch (const InputError&) {
      ++rejected;
    } catch (const grasp::GraspError&) {
      ++rejected;
    } catch (const std::exception& e) {
      FAIL() << "escaped as " << typeid(e).name() << ": " << e.what() << "\n" << text;
    }
  }
  EXPECT_GT(accepted, 100);
  EXPECT_GT(rejected, 100);
}

}  // namespace
}  // namespace coopmanip::io
