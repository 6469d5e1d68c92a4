// summary.json figures against hand-computed ones on synthetic samples.

#include "io/run_summary.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "io/scenario.hpp"
#include "support/cell_yaml.hpp"
#include "support/gantry_cell.hpp"

namespace {

using namespace coopmanip;

sim::Sample sampleAt(double t, control::Mode mode) {
  sim::Sample s;
  s.t = t;
  s.mode = mode;
  s.desired.p = Eigen::Vector3d(0, 0, 0.4);
  s.desired.q_WO = Eigen::Quaterniond::Identity();
  s.object.p_WC = s.desired.p;
  s.moments_meas.setZero();
  s.tension_cmd[0] = -15.0;
  for (int i = 0; i < 2; ++i) s.grasp[i].p_WG = Eigen::Vector3d(0, i ? 0.16 : -0.16, 0.4);
  return s;
}

TEST(RunSummary, FiguresOverTheCooperativePhaseAfterItsFirstSecond) {
  io::RunSummary summary(1.0);
  // 0.1 s stabilising (ignored), 1 s settling with large errors (ignored), then 2 s measured.
  const double dt = 0.001;
  long k = 0;
  for (; k < 100; ++k) summary.add(sampleAt(k * dt, control::Mode::kStabilising));
  double sq = 0, mx = 0, tsum = 0, tsq = 0, terr = 0;
  long n = 0;
  for (; k < 3100; ++k) {
    sim::Sample s = sampleAt(k * dt, control::Mode::kCooperative);
    const bool window = s.t >= 0.1 + 1.0 - 1e-12;
    const double e = window ? 1e-3 * std::sin(0.37 * k) : 0.05;
    s.object.p_WC.y() += e;
    s.tension_meas[0] = -15.0 + (window ? 0.2 * std::cos(0.11 * k) : 5.0);
    s.object.q_WO =
        Eigen::Quaterniond(Eigen::AngleAxisd((window ? 0.1 : 3.0) * M_PI / 180.0, Eigen::Vector3d::UnitX()));
    s.grasp[0].friction_use = window ? 0.5 + 0.4 * (k == 2000) : 1.0;
    summary.add(s);
    if (window) {
      sq += e * e;
      mx = std::max(mx, std::abs(e));
      tsum += s.tension_meas[0];
      tsq += s.tension_meas[0] * s.tension_meas[0];
      terr = std::max(terr, std::abs(s.tension_meas[0] - s.tension_cmd[0]));
      ++n;
    }
  }
  const auto f = summary.figures();
  EXPECT_EQ(f.control_steps, 3100);
  EXPECT_NEAR(f.duration_s, 3.1, 1e-9);
  EXPECT_NEAR(f.cooperative_start_s, 0.1, 1e-12);
  EXPECT_EQ(f.window_steps, n);
  EXPECT_NEAR(f.tracking_rms_m, std::sqrt(sq / n), 1e-12);
  EXPECT_NEAR(f.tracking_max_m, mx, 1e-9);  // the object also tilts: the COM error is the y offset only
  EXPECT_NEAR(f.orientation_max_deg, 0.1, 1e-9);
  EXPECT_NEAR(f.orientation_rms_deg, 0.1, 1e-9);
  const double mean = tsum / n;
  EXPECT_NEAR(f.tension_meas_mean_N, mean, 1e-9);
  EXPECT_NEAR(f.tension_meas_std_N, std::sqrt((tsq - n * mean * mean) / (n - 1)), 1e-6);
  EXPECT_NEAR(f.tension_error_max_N, terr, 1e-12);  // the worst cycle's, not the mean's error
  EXPECT_NEAR(f.tension_meas_rms_N, std::sqrt(tsq / n), 1e-9);  // the squeeze against none
  EXPECT_GT(f.tension_error_max_N, std::abs(mean + 15.0) + 0.1);
  EXPECT_NEAR(f.friction_use_max, 0.9, 1e-12);
  EXPECT_DOUBLE_EQ(f.tension_cmd_N, -15.0);
  EXPECT_EQ(f.whole.friction_over_margin_steps, 1000 + 1) << "the settling second, and the one window spike";

  // The whole phase, from its first cycle, sees the settling second the window leaves out.
  const auto& w = f.whole;
  EXPECT_EQ(w.steps, 3000);
  EXPECT_NEAR(w.start_s, 0.1, 1e-12);
  EXPECT_NEAR(w.tracking_max_m, 0.05, 1e-12);
  EXPECT_NEAR(w.tracking_rms_m, std::sqrt((1000 * 0.05 * 0.05 + sq) / 3000), 1e-12);
  EXPECT_NEAR(w.orientation_max_deg, 3.0, 1e-9);
  EXPECT_NEAR(w.orientation_rms_deg, std::sqrt((1000 * 9.0 + 2000 * 0.01) / 3000), 1e-9);
  EXPECT_NEAR(w.tension_error_max_N, 5.0, 1e-9);
  EXPECT_DOUBLE_EQ(w.friction_use_max, 1.0);
}

// A cell's scheme and load distribution are the summary's, and its peak joint torque against each joint's limit.
TEST(RunSummary, TheSchemeAndThePeakJointTorque) {
  const io::Scenario scenario =
      io::loadScenario(test::sourcePath("scenarios/two_puma_box.yaml"), {"controller.scheme=leader_follower"});
  const sim::LoopModel model(scenario.loop);
  const sim::LoopData data(model);
  io::RunSummary summary;
  summary.describeCell(model, data);
  const double limit = model.controller.arms[1].torqueLimits()[2];
  for (int k = 0; k < 1500; ++k) {
    sim::Sample s = sampleAt(0.001 * k, control::Mode::kCooperative);
    for (int i = 0; i < 2; ++i) s.torques[i].setZero(model.controller.arms[i].dof());
    s.torques[1][2] = k == 1400 ? -0.5 * limit : 0.1;
    summary.add(s);
  }
  const auto f = summary.figures();
  EXPECT_DOUBLE_EQ(f.joint_torque_max_Nm, 0.5 * limit);
  EXPECT_DOUBLE_EQ(f.joint_torque_max_ratio, 0.5);
  const auto j = nlohmann::json::parse(summary.json(1.0, "gantry", "weld"));
  EXPECT_EQ(j["scheme"], "leader_follower");
}

// Per grasp: the share of the run it stuck and how often it let go; the headline tension of a linkage of
// several members is the member furthest from its command.
TEST(RunSummary, TheStickPerGraspAndTheWorstMemberAsTheHeadline) {
  io::RunSummary two(0.0);
  const int stuck_1[] = {0, 1, 1, 0, 1, 1, 1, 0, 0, 1};  // engaged three times, let go twice
  for (int k = 0; k < 10; ++k) {
    sim::Sample s = sampleAt(k * 0.001, control::Mode::kCooperative);
    s.grasp[0].sticking = stuck_1[k];
    s.grasp[1].sticking = true;
    two.add(s);
  }
  const nlohmann::json j = nlohmann::json::parse(two.json(0.0, "s", "friction"));
  ASSERT_EQ(j["stick"].size(), 2u);
  EXPECT_EQ(j["stick"][0]["arm"], "arm 1") << "a summary not told its cell numbers its arms";
  EXPECT_EQ(j["stick"][0]["releases"], 2);
  EXPECT_DOUBLE_EQ(j["stick"][0]["stuck_share"].get<double>(), 0.6);
  EXPECT_EQ(j["stick"][1]["releases"], 0);
  EXPECT_EQ(j["tension_member"], nlohmann::json::array({1, 2}));

  const sim::LoopModel model(test::gantryCell(3));
  const sim::LoopData data(model);
  io::RunSummary three(0.0);
  three.describeCell(model, data);
  for (int k = 0; k < 100; ++k) {
    sim::Sample s = sampleAt(k * 0.001, control::Mode::kCooperative);
    s.tension_cmd.setConstant(3, -10.0);
    s.tension_meas = s.tension_cmd;
    s.tension_meas[1] += 0.5 * std::sin(0.3 * k);  // member 2 off by up to 0.5 N, the others by 0.1
    s.tension_meas[0] += 0.1;
    s.tension_meas[2] -= 0.1;
    three.add(s);
  }
  const io::RunSummary::Figures f = three.figures();
  EXPECT_EQ(f.tension_member, 1);
  const nlohmann::json j3 = nlohmann::json::parse(three.json(0.0, "s", "weld"));
  EXPECT_EQ(j3["tension_member"], nlohmann::json(j3["members"][1]));
  EXPECT_NEAR(f.tension_meas_mean_N, -10.0, 0.05) << "member 2's mean, not member 1's -9.9";
}

TEST(RunSummary, ARunThatEndsBeforeTheWindowSaysSoWithNulls) {
  io::RunSummary summary(1.0);
  for (int k = 0; k < 100; ++k) summary.add(sampleAt(0.001 * k, control::Mode::kStabilising));
  for (int k = 100; k < 500; ++k) {
    sim::Sample s = sampleAt(0.001 * k, control::Mode::kCooperative);
    s.object.p_WC.y() += 0.002;
    s.tension_meas[0] = -14.0;
    summary.add(s);
  }
  const auto f = summary.figures();
  EXPECT_EQ(f.window_steps, 0);
  EXPECT_EQ(f.whole.steps, 400);
  const auto j = nlohmann::json::parse(summary.json(0.1, "two_puma_box", "friction"));
  for (const char* key : {"window_start_s", "tracking_rms_m", "tracking_max_m", "orientation_rms_deg", "orientation_max_deg",
                          "tension_meas_mean_N", "tension_meas_std_N", "tension_error_max_N",
                          "tension_error_rms_N", "internal_moment_meas_max_Nm", "friction_use_max",
                          "grasp_slip_max_m", "joint_limit_margin_min_deg"})
    EXPECT_TRUE(j[key].is_null()) << key << " is " << j[key] << ", not null, with no window";
  EXPECT_EQ(j["window_steps"], 0);
  const auto& phase = j["cooperative_phase"];
  EXPECT_EQ(phase["steps"], 400);
  EXPECT_NEAR(phase["tracking_rms_m"].get<double>(), 0.002, 1e-12);
  EXPECT_NEAR(phase["tension_error_rms_N"].get<double>(), 1.0, 1e-12);

  // Never cooperative: the phase's figures are null too.
  io::RunSummary never(1.0);
  for (int k = 0; k < 50; ++k) never.add(sampleAt(0.001 * k, control::Mode::kStabilising));
  const auto n = nlohmann::json::parse(never.json(0.1, "two_puma_box", "friction"));
  EXPECT_EQ(n["cooperative_phase"]["steps"], 0);
  EXPECT_TRUE(n["cooperative_phase"]["tracking_rms_m"].is_null());
}

TEST(RunSummary, JsonHasEveryFigureAndTheEvents) {
  io::RunSummary summary;
  for (int k = 0; k < 10; ++k) summary.add(sampleAt(0.001 * k, control::Mode::kStabilising));
  summary.addEvent({0.0042, control::SafetyKind::kDropped, "robot 1 dropped the object"});
  const auto j = nlohmann::json::parse(summary.json(0.5, "two_puma_box", "friction"));
  for (const char* key :
       {"duration_s", "control_steps", "wall_s", "realtime_factor", "tracking_rms_m", "tracking_max_m",
        "orientation_max_deg", "tension_cmd_N", "tension_meas_mean_N", "tension_meas_std_N",
        "internal_moment_meas_max_Nm", "friction_use_max", "dropped", "safety_events", "tension_meas_rms_N",
        "joint_torque_max_Nm", "joint_torque_max_ratio"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["scheme"], "augmented_object") << "a summary not told its cell: the default scheme";
  EXPECT_EQ(j["load_distribution"], "virtual_linkage");
  EXPECT_EQ(j["control_steps"], 10);
  EXPECT_NEAR(j["realtime_factor"].get<double>(), 0.01 / 0.5, 1e-12);
  EXPECT_TRUE(j["dropped"].get<bool>());
  ASSERT_EQ(j["safety_events"].size(), 1u);
  EXPECT_EQ(j["safety_events"][0]["kind"], "dropped");
  EXPECT_DOUBLE_EQ(j["safety_events"][0]["t"].get<double>(), 0.0042);
  EXPECT_EQ(j["safety_events"][0]["message"], "robot 1 dropped the object");
}

}  // namespace
