// The run's signals described once from the cell: the reference cell keeps its log's names, other cells
// extend them per arm, grasp and member, and a row holds every signal where its columns say.

#include "io/signal_schema.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "support/gantry_cell.hpp"

namespace {

using namespace coopmanip;

std::string col(const std::string& prefix, int i, const std::string& suffix = "") {
  return prefix + std::to_string(i) + suffix;
}

TEST(SignalSchema, TheReferenceCellKeepsItsLogColumns) {
  // The names log.csv has for two seven-joint arms, in their order (the desired orientation since the paths
  // took full poses, the stick's state and the push on the object since they are logged: new columns come last).
  std::vector<std::string> expected = {"t",      "mode",   "obj_x",  "obj_y",  "obj_z",  "obj_qw",
                                       "obj_qx", "obj_qy", "obj_qz", "des_x",  "des_y",  "des_z",
                                       "des_qw", "des_qx", "des_qy", "des_qz"};
  for (int i = 1; i <= 2; ++i)
    for (const char* a : {"_x", "_y", "_z"}) expected.push_back(col("g", i, a));
  for (int i = 1; i <= 2; ++i) {
    for (const char* a : {"_x", "_y", "_z"}) expected.push_back(col("f", i, a));
    for (const char* a : {"_x", "_y", "_z"}) expected.push_back(col("m", i, a));
  }
  expected.push_back("tension_cmd");
  expected.push_back("tension_meas");
  for (int k = 1; k <= 5; ++k) expected.push_back(col("moment_cmd_", k));
  for (int k = 1; k <= 5; ++k) expected.push_back(col("moment_meas_", k));
  for (const char* what : {"tau", "q"})
    for (int i = 1; i <= 2; ++i)
      for (int j = 1; j <= 7; ++j) expected.push_back(col(what, i, col("_", j)));
  for (int i = 1; i <= 2; ++i) expected.push_back(col("friction_use_", i));
  for (int i = 1; i <= 2; ++i) expected.push_back(col("grip_", i));
  expected.push_back("tension_sensed");
  for (int k = 1; k <= 5; ++k) expected.push_back(col("moment_sensed_", k));
  for (int i = 1; i <= 2; ++i) expected.push_back(col("stuck_", i));  // since the stick is logged
  for (const char* a : {"_x", "_y", "_z"}) expected.push_back(std::string("push_f") + a);  // and the push
  const io::SignalSchema schema({"robot1", "robot2"}, {7, 7}, {{0, 1}}, 5);
  EXPECT_EQ(schema.columns(), expected);
}

TEST(SignalSchema, ThreeArmsOfTwoKindsGetAColumnPerMemberAndPerJoint) {
  const int members = grasp::memberCount(3), moments = grasp::internalMomentCount(3);
  const io::SignalSchema schema({"left", "middle", "right"}, {7, 6, 7}, {{0, 1}, {0, 2}, {1, 2}}, moments);
  for (const char* name : {"g3_z", "m3_x", "tension_cmd_1", "tension_meas_3", "moment_cmd_9", "moment_meas_1",
                           "tau2_6", "q3_7", "friction_use_3"})
    EXPECT_GE(schema.column(name), 0) << name;
  for (const char* name : {"tension_cmd", "tension_meas_4", "moment_cmd_10", "tau2_7", "q4_1"})
    EXPECT_EQ(schema.column(name), -1) << name;
  const io::Signal* torque = schema.find("arm.torque", 1);
  ASSERT_NE(torque, nullptr);
  EXPECT_EQ(torque->columns.size(), 6u);
  EXPECT_EQ(torque->scope, io::Signal::Scope::kArm);
  EXPECT_EQ(schema.columns()[torque->offset], "tau2_1");
  EXPECT_EQ(schema.find("member.tension_measured", 2)->columns[0], "tension_meas_3");
  EXPECT_EQ(schema.find("arm.torque", 3), nullptr);

  // A row: every value where its column's name says, and exactly width() of them.
  sim::Sample s;
  s.t = 1.5;
  s.mode = control::Mode::kCooperative;
  s.object.p_WC = Eigen::Vector3d(0.1, 0.2, 0.3);
  s.tension_cmd.setConstant(members, -10.0);
  s.tension_meas.setLinSpaced(members, -11.0, -9.0);
  s.moments_cmd.setZero(moments);
  s.moments_meas.setLinSpaced(moments, 1.0, 9.0);
  const int joints[3] = {7, 6, 7};
  for (int i = 0; i < 3; ++i) {
    s.grasp[i].p_WG = Eigen::Vector3d(i, 10 + i, 20 + i);
    s.grasp[i].m_W = Eigen::Vector3d(-i, 0, 0);
    s.grasp[i].friction_use = 0.1 * i;
    s.torques[i].setLinSpaced(joints[i], 100.0 * i, 100.0 * i + joints[i] - 1);
    s.arms[i].q.setConstant(joints[i], 0.5 * i);
  }
  std::vector<double> row(schema.width() + 1, -12345.0);
  schema.fill(s, row.data());
  EXPECT_EQ(row.back(), -12345.0) << "fill wrote past width()";
  const auto at = [&](const char* name) { return row[schema.column(name)]; };
  EXPECT_EQ(at("t"), 1.5);
  EXPECT_EQ(at("mode"), 1.0);
  EXPECT_EQ(at("obj_y"), 0.2);
  EXPECT_EQ(at("g3_y"), 12.0);
  EXPECT_EQ(at("m3_x"), -2.0);
  EXPECT_EQ(at("tension_cmd_2"), -10.0);
  EXPECT_EQ(at("tension_meas_3"), -9.0);
  EXPECT_EQ(at("moment_meas_9"), 9.0);
  EXPECT_EQ(at("tau2_6"), 105.0);
  EXPECT_EQ(at("tau3_1"), 200.0);
  EXPECT_EQ(at("q2_1"), 0.5);
  EXPECT_EQ(at("friction_use_3"), 0.2);
}

// What the live page and Redis get: a selection of the signals, its columns numbered anew, each one's column
// in the whole schema kept so a frame can be gathered from a log row.
TEST(SignalSchema, ASelectionKeepsItsSignalsInOrderAndSaysWhereEachColumnCameFrom) {
  const io::SignalSchema schema({"left", "middle", "right"}, {7, 6, 7}, {{0, 1}, {0, 2}, {1, 2}}, 9);
  std::vector<int> source;
  const io::SignalSchema live = schema.select({"arm.torque", "time", "member.tension_measured"}, &source);
  ASSERT_EQ(live.width(), 1u + 3u + 20u);
  EXPECT_EQ(live.columns().front(), "t");
  EXPECT_EQ(live.columns()[1], "tension_meas_1");
  EXPECT_EQ(live.find("arm.torque", 1)->offset, 4u + 7u);
  EXPECT_EQ(live.find("arm.torque", 1)->columns.front(), "tau2_1");
  ASSERT_EQ(source.size(), live.width());
  for (std::size_t c = 0; c < source.size(); ++c) EXPECT_EQ(schema.columns()[source[c]], live.columns()[c]);
  EXPECT_EQ(live.memberPairs(), schema.memberPairs());
  EXPECT_EQ(live.armNames(), schema.armNames());
  EXPECT_THROW(schema.select({"arm.velocity"}), std::invalid_argument);
  sim::Sample s;
  std::vector<double> row(schema.width());
  EXPECT_THROW(live.fill(s, row.data()), std::logic_error);
}

// The loop's members for three arms: every pair, in the order the loop's own linkage has them (its tension
// columns, summary.json's members); and the arms by name with their joint counts.
TEST(SignalSchema, ALoopsSchemaHasTheLoopsMembers) {
  const sim::LoopModel model(test::gantryCell(3));
  const sim::LoopData data(model);
  const io::SignalSchema schema = io::SignalSchema::of(model);
  ASSERT_EQ(schema.members(), data.sensing.memberCount());
  for (int k = 0; k < schema.members(); ++k) {
    EXPECT_EQ(schema.memberPairs()[k][0], data.sensing.members()(0, k)) << k;
    EXPECT_EQ(schema.memberPairs()[k][1], data.sensing.members()(1, k)) << k;
  }
  EXPECT_EQ(schema.memberPairs(), (std::vector<io::SignalSchema::Member>{{0, 1}, {0, 2}, {1, 2}}));
  EXPECT_EQ(schema.armNames(), (std::vector<std::string>{"gantry1", "gantry2", "gantry3"}));
  EXPECT_EQ(schema.find("arm.position", 2)->columns.size(), 6u);
}

}  // namespace
