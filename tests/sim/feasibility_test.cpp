// The feasibility check against the real simulation: the torques it predicts along the path are those the
// controller then sends, the path it follows is the one the closed loop takes, and the contacts a pose must not
// have are found where they are.

#include "coopmanip/sim/feasibility.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>

#include "coopmanip/sim/cell.hpp"
#include "coopmanip/sim/pose_collisions.hpp"
#include "io/feasibility_report.hpp"
#include "support/reference_scene.hpp"

namespace {

using namespace coopmanip;

// The largest |tau_j| / limit_j each arm's sent torques reach in the cooperative phase after its first second.
std::vector<double> sentTorquePeaks(const io::Scenario& scenario, double duration) {
  const sim::LoopModel model(scenario.loop);
  sim::LoopData data(model);
  data.setpoint = scenario.setpoint;
  sim::reset(model, data);
  std::vector<double> peak(model.world.arms.size(), 0.0);
  double start = -1.0;
  for (long k = 0; k < std::lround(duration / model.control_period); ++k) {
    EXPECT_EQ(sim::cycle(model, data), nullptr);
    const sim::Sample& s = data.sample;
    if (s.mode != control::Mode::kCooperative) continue;
    if (start < 0.0) start = s.t;
    if (s.t < start + 1.0) continue;
    for (std::size_t i = 0; i < peak.size(); ++i) {
      const model::RobotModel& robot = model.controller.arms[i];
      for (int j = 0; j < robot.armDof(); ++j)
        peak[i] = std::max(peak[i], std::abs(s.torques[i][j]) / std::min(robot.torqueLimits()[j], model.controller.gains.torque_limit));
    }
  }
  return peak;
}

TEST(Feasibility, ThePredictedPeakTorquesAreWhatTheControllerSends) {
  for (const char* grasp : {"weld", "friction"}) {
    const io::Scenario scenario = test::referenceScenario({std::string("grasp.type=") + grasp});
    const sim::LoopModel model(scenario.loop);
    const sim::FeasibilityReport report = io::checkScenario(scenario, model);
    ASSERT_TRUE(report.feasible()) << report.failures.front().message;
    const std::vector<double> sent = sentTorquePeaks(scenario, 10.0);
    for (std::size_t i = 0; i < sent.size(); ++i) {
      EXPECT_NEAR(report.arms[i].torque_ratio, sent[i], 0.1 * sent[i]) << grasp << " arm " << i + 1;
      std::printf("%s arm %zu: peak torque predicted %.1f %%, sent %.1f %% of the limit\n", grasp, i + 1,
                  100 * report.arms[i].torque_ratio, 100 * sent[i]);
    }
  }
}

// With the optimal internal forces the check predicts with the optimiser's choice, as the controller makes it,
// not with the fixed forces' tension setting (which the run does not use).
TEST(Feasibility, WithOptimalInternalForcesThePredictedTorquesAreWhatTheOptimiserAsks) {
  const io::Scenario scenario = test::referenceScenario({"controller.internal_forces=optimal"});
  const sim::LoopModel model(scenario.loop);
  const sim::FeasibilityReport report = io::checkScenario(scenario, model);
  ASSERT_TRUE(report.feasible()) << report.failures.front().message;
  const std::vector<double> sent = sentTorquePeaks(scenario, 10.0);
  for (std::size_t i = 0; i < sent.size(); ++i) {
    EXPECT_NEAR(report.arms[i].torque_ratio, sent[i], 0.05 * sent[i]) << "arm " << i + 1;
    std::printf("optimal, arm %zu: peak torque predicted %.1f %%, sent %.1f %% of the limit\n", i + 1,
                100 * report.arms[i].torque_ratio, 100 * sent[i]);
  }
  const io::Scenario squeezed =
      test::referenceScenario({"controller.internal_forces=optimal", "controller.internal_tension=-60"});
  const sim::LoopModel squeezed_model(squeezed.loop);
  const sim::FeasibilityReport same = io::checkScenario(squeezed, squeezed_model);
  for (std::size_t i = 0; i < sent.size(); ++i)
    EXPECT_EQ(same.arms[i].torque_ratio, report.arms[i].torque_ratio) << "the unused tension setting counted";
}

TEST(Feasibility, TheReferencePathKeepsEveryGraspInReachAndFarFromSingular) {
  const io::Scenario scenario = test::referenceScenario();
  const sim::LoopModel model(scenario.loop);
  const sim::FeasibilityReport report = io::checkScenario(scenario, model);
  ASSERT_EQ(report.arms.size(), 2u);
  EXPECT_EQ(report.samples, 301) << "the sine's 3 s period at 100 Hz: the rest of the 10 s run repeats it";
  for (const sim::ArmFeasibility& a : report.arms) {
    EXPECT_LT(a.reach_error, 1e-6);
    EXPECT_LT(a.jump, 0.05) << "rad between two samples at 100 Hz";
    EXPECT_GT(a.manipulability, 0.05);
    EXPECT_EQ(a.margin_joint, -1) << "the PUMA's joints have no ranges";
  }
}

TEST(Feasibility, APoseIsCheckedForEveryContactItMustNotHave) {
  // The reference pose: only the pads touch the box.
  const io::Scenario box = test::referenceScenario();
  const sim::LoopModel box_model(box.loop);
  sim::WorldData box_data(box_model.world);
  sim::reset(box_model.world, box_data);
  EXPECT_TRUE(sim::poseCollisions(box_model.world, box_data).empty());
  // The three Pandas' pose is clean; a Panda at q = 0 has its link 5 capsule 1 cm inside its own hand's.
  const std::string table = test::sourcePath("scenarios/three_panda_table.yaml");
  for (const bool folded : {false, true}) {
    const io::Scenario cell =
        io::loadScenario(table, folded ? std::vector<std::string>{"arms.back.initial_q_deg=[0, 0, 0, 0, 0, 0, 0]"}
                                       : std::vector<std::string>{});
    const sim::LoopModel model(cell.loop);
    sim::WorldData data(model.world);
    sim::reset(model.world, data);
    const std::vector<sim::PoseCollision> hits = sim::poseCollisions(model.world, data);
    if (!folded) {
      EXPECT_TRUE(hits.empty()) << hits.front().geom << " touches " << hits.front().other_geom;
      continue;
    }
    ASSERT_EQ(hits.size(), 1u);
    EXPECT_EQ(hits[0].arm, 2);
    EXPECT_EQ(hits[0].other_arm, 2) << "with itself";
    EXPECT_NE(hits[0].geom.find("link5_capsule") + hits[0].other_geom.find("link5_capsule"), 2 * std::string::npos);
    EXPECT_NEAR(hits[0].depth, 0.0106, 0.001);
  }
}

TEST(Feasibility, FailuresComeInTimeOrderNamingTheArmTheTimeAndTheLimit) {
  const io::Scenario scenario = test::referenceScenario({"object.mass=40", "trajectory.type=point_to_point",
                                                         "trajectory.target=[0, 0, 1.8]"});
  const sim::LoopModel model(scenario.loop);
  const sim::FeasibilityReport report = io::checkScenario(scenario, model);
  ASSERT_FALSE(report.feasible());
  for (std::size_t k = 1; k < report.failures.size(); ++k) EXPECT_LE(report.failures[k - 1].t, report.failures[k].t);
  bool reach = false, torque = false;
  for (const sim::FeasibilityFailure& f : report.failures) {
    reach = reach || f.message.find("out of reach by") != std::string::npos;
    torque = torque || f.message.find("predicted at t = ") != std::string::npos;
    EXPECT_TRUE(f.message.rfind("robot1", 0) == 0 || f.message.rfind("robot2", 0) == 0) << f.message;
  }
  EXPECT_TRUE(reach);
  EXPECT_TRUE(torque);
}

// A follow that asks only whether the arm keeps its grasp (the choice among inverse-kinematics solutions) stops
// at the first sample past a limit, on the same joint path as the whole follow, and is the whole follow where
// nothing fails.
TEST(Feasibility, AFollowAskingOnlyWhetherStopsAtTheFirstFailureOnTheSamePath) {
  for (const auto& [target, reachable] : {std::pair{"[0, 0, 1.6]", false}, std::pair{"[0.02, 0, 0.72]", true}}) {
    const io::Scenario scenario = io::loadScenario(
        test::sourcePath("scenarios/two_panda_tray.yaml"),
        {"trajectory.type=point_to_point", "trajectory.center=[0, 0, 0.7]", std::string("trajectory.target=") + target,
         "trajectory.period=2"});
    const sim::LoopModel model(scenario.loop);
    const sim::ObjectGrasp* grasp = sim::graspOf(scenario.cell.object, "left");
    ASSERT_NE(grasp, nullptr);
    const Eigen::Isometry3d X_CG = Eigen::Translation3d(-sim::objectMassProperties(scenario.cell.object).com) * grasp->X_OG;
    sim::FeasibilityOptions options;
    options.duration = io::checkedSpan(scenario.setpoint.trajectory, scenario.duration);
    const std::vector<control::DesiredState> path = sim::samplePath(scenario.setpoint.trajectory, options);
    const model::RobotModel& robot = model.controller.arms[0];
    std::vector<model::ArmVector> whole, until_failure;
    const sim::ArmFeasibility all = sim::followGrasp(robot, model.world.arms[0].q0, X_CG, path, options, &whole);
    options.stop_at_failure = true;
    const sim::ArmFeasibility first = sim::followGrasp(robot, model.world.arms[0].q0, X_CG, path, options, &until_failure);
    std::vector<sim::FeasibilityFailure> failed_all, failed_first;
    sim::judgeArm(robot, "left", 0, all, options, failed_all);
    sim::judgeArm(robot, "left", 0, first, options, failed_first);
    ASSERT_EQ(whole.size(), path.size());
    ASSERT_LE(until_failure.size(), whole.size());
    for (std::size_t k = 0; k < until_failure.size(); ++k) EXPECT_EQ(until_failure[k], whole[k]) << target << " sample " << k;
    EXPECT_EQ(failed_all.empty(), reachable) << target << (failed_all.empty() ? "" : failed_all.front().message);
    EXPECT_EQ(failed_first.empty(), reachable) << target;
    if (reachable) {
      EXPECT_EQ(until_failure.size(), whole.size()) << target;
      EXPECT_EQ(first.margin, all.margin);
      EXPECT_EQ(first.manipulability, all.manipulability);
    } else {
      EXPECT_LT(until_failure.size(), whole.size()) << target;
    }
  }
}

}  // namespace
