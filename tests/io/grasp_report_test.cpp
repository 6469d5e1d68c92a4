#include "io/grasp_report.hpp"

#include <gtest/gtest.h>

#include "coopmanip/grasp/grasp_error.hpp"

namespace coopmanip::io {
namespace {

GraspProblem table() {
  return parseGraspProblem(R"(
reference: [0, 0, 0]
grasps:
  - {name: alice, position: [1.0, 0.0, 0.0], arm_dof: 7}
  - {name: bob, position: [-1.0, 0.5, 0.0], arm_dof: 7}
  - {name: carol, position: [-1.0, -0.5, 0.0], arm_dof: 7}
resultant: {force: [0, 0, 100]}
internal: {tensions: -5}
)", "table.yaml");
}

TEST(GraspReport, TextShowsBlocksDimensionsWrenchesAndMobility) {
  const std::string text = textReport(analyse(table()));
  for (const char* part : {"G (18×18)", "W_f (6×9)", "W_m (6×9)", "E (9×3)", "Ē (3×9)", "Ĩ (9×9)",
                           "Ē   = (EᵀE)⁻¹ Eᵀ", "alice", "total DOF                  21",
                           "internal forces, moments   12", "redundant                   3"})
    EXPECT_NE(text.find(part), std::string::npos) << "missing '" << part << "' in\n" << text;
}

TEST(GraspReport, JsonRecomputesInternalForcesFromTheWrenches) {
  const auto j = jsonReport(analyse(table()));
  EXPECT_EQ(j["n"], 3);
  EXPECT_EQ(j["G"].size(), 18u);
  EXPECT_EQ(j["G"][0].size(), 18u);
  EXPECT_EQ(j["W"].size(), 6u);
  EXPECT_EQ(j["Ebar"].size(), 3u);
  EXPECT_EQ(j["members"][2], nlohmann::json({2, 3}));
  EXPECT_EQ(j["wrenches"][1]["name"], "bob");
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(j["internal"]["tensions"][k].get<double>(), -5.0, 1e-12);
  EXPECT_NEAR(j["resultant"]["force"][2].get<double>(), 100.0, 1e-12);
  EXPECT_EQ(j["mobility"]["redundant"], 3);
  EXPECT_EQ(j["mobility"]["per_arm"], nlohmann::json({1, 1, 1}));
  // Alice, alone 1 m on one side of O, balances bob and carol 1 m on the other: 50 N against 25 + 25 N.
  EXPECT_NEAR(j["wrenches"][0]["force"][2].get<double>(), 50.0, 1e-12);
  EXPECT_NEAR(j["wrenches"][1]["force"][2].get<double>(), 25.0, 1e-12);
}

TEST(GraspReport, TwoGraspsShowBendingAxes) {
  const auto p = parseGraspProblem("grasps: [{position: [0, -0.16, 0.4]}, {position: [0, 0.17, 0.4]}]\n", "two");
  const std::string text = textReport(analyse(p));
  EXPECT_NE(text.find("Bending axes"), std::string::npos);
  EXPECT_NE(text.find("Ē   = [ -e₁₂ᵀ/2   e₁₂ᵀ/2 ]"), std::string::npos);
  EXPECT_EQ(jsonReport(analyse(p)).count("mobility"), 0u);
}

TEST(GraspReport, DegenerateLayoutRaises) {
  const auto p = parseGraspProblem(
      "grasps: [{position: [0, 0, 0]}, {position: [1, 0, 0]}, {position: [2, 0, 0]}]\n", "line.yaml");
  EXPECT_THROW(analyse(p), grasp::GraspError);
}

}  // namespace
}  // namespace coopmanip::io
