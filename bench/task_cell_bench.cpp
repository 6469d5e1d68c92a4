// The cell from its task: inverse kinematics of one arm from a cold start, and the feasibility check of a 10 s
// trajectory for four arms, each beside a naive baseline in the same run.
//   BM_IkColdStart/arm         solveIk from the arm's first seed (mid-range; the PUMA: zero) to a reachable
//                              grasp frame, on the Jacobian of coopmanip's arm model
//   BM_IkColdStartNaive/arm    the same iteration on a finite-difference Jacobian (n + 1 kinematics passes)
//   BM_CheckFourArms           `coopmanip check` of scenarios/four_arm_panel.yaml, 10 s at 100 Hz
//   BM_CheckFourArmsNaive      the same path with every sample solved from the arm's initial pose (no
//                              continuation from the last sample)
// arm: 0 PUMA 560, 1 Panda.

#include <benchmark/benchmark.h>

#include <random>

#include "coopmanip/model/inverse_kinematics.hpp"
#include "coopmanip/sim/feasibility.hpp"
#include "io/feasibility_report.hpp"
#include "io/scenario.hpp"

namespace {

using namespace coopmanip;
using model::ArmVector;

struct ArmCase {
  std::unique_ptr<model::RobotModel> robot;
  std::unique_ptr<model::RobotData> data;
  std::vector<Eigen::Isometry3d> targets;
  ArmVector seed;
};

// 16 grasp frames the arm can take (from random joint angles inside its ranges less 10 deg).
ArmCase armCase(int arm) {
  const std::string file =
      std::string(COOPMANIP_SOURCE_DIR) + (arm == 0 ? "/models/puma560_gripper.xml" : "/models/panda.xml");
  ArmCase c;
  c.robot = std::make_unique<model::RobotModel>(file, Eigen::Isometry3d::Identity(), Eigen::Vector3d(0, 0, -9.8));
  c.data = std::make_unique<model::RobotData>(*c.robot);
  const model::RobotModel& r = *c.robot;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 16; ++k) {
    ArmVector q = ArmVector::Zero(r.dof());
    for (int j = 0; j < r.armDof(); ++j) {
      const bool ranged = std::isfinite(r.lowerLimits()[j]);
      const double lo = ranged ? r.lowerLimits()[j] + 0.1745 : -3.0, hi = ranged ? r.upperLimits()[j] - 0.1745 : 3.0;
      q[j] = lo + u(rng) * (hi - lo);
    }
    model::update(r, *c.data, q, ArmVector::Zero(r.dof()));
    c.targets.push_back(model::graspPose(r, *c.data));
  }
  c.seed = model::ikSeeds(r, 1, ArmVector(), 0.0).front();
  return c;
}

// The naive twin: the same damped least squares, its Jacobian by forward differences of the site's pose.
model::IkSolution naiveIk(const model::RobotModel& robot, model::RobotData& data, const Eigen::Isometry3d& target,
                          const ArmVector& seed) {
  const int n = robot.dof(), na = robot.armDof();
  const auto pose = [&](const ArmVector& q) {
    data.q = q;
    mju_copy(data.mj->qpos, q.data(), robot.mj()->nq);
    mj_kinematics(robot.mj(), data.mj.get());
    return model::graspPose(robot, data);
  };
  const auto error = [&](const Eigen::Isometry3d& X) {
    model::Vector6 e;
    const Eigen::AngleAxisd r(target.linear() * X.linear().transpose());
    e << target.translation() - X.translation(), r.angle() * r.axis();
    return e;
  };
  model::IkSolution s;
  s.q = seed;
  double lambda = 1e-3;
  model::Vector6 e = error(pose(s.q));
  for (s.iterations = 0; s.iterations < 300; ++s.iterations) {
    if (e.head<3>().norm() < 1e-7 && e.tail<3>().norm() < 1e-6) {
      s.converged = true;
      break;
    }
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, n);
    const Eigen::Isometry3d X0 = pose(s.q);
    for (int j = 0; j < na; ++j) {
      ArmVector qj = s.q;
      qj[j] += 1e-7;
      const Eigen::Isometry3d Xj = pose(qj);
      J.block<3, 1>(0, j) = (Xj.translation() - X0.translation()) / 1e-7;
      const Eigen::AngleAxisd r(Xj.linear() * X0.linear().transpose());
      J.block<3, 1>(3, j) = r.angle() * r.axis() / 1e-7;
    }
    const Eigen::MatrixXd A = J * J.transpose() + lambda * lambda * Eigen::MatrixXd::Identity(6, 6);
    const ArmVector trial = s.q + ArmVector(J.transpose() * A.ldlt().solve(e));
    const model::Vector6 e_trial = error(pose(trial));
    if (e_trial.squaredNorm() < e.squaredNorm()) {
      s.q = trial, e = e_trial, lambda = std::max(0.5 * lambda, 1e-6);
    } else {
      lambda = std::min(4.0 * lambda, 10.0);
    }
  }
  s.position_error = e.head<3>().norm();
  return s;
}

void BM_IkColdStart(benchmark::State& state) {
  ArmCase c = armCase(static_cast<int>(state.range(0)));
  std::size_t k = 0;
  long converged = 0, solves = 0, iterations = 0;
  for (auto _ : state) {
    const model::IkSolution s = model::solveIk(*c.robot, *c.data, c.targets[k++ % c.targets.size()], c.seed, ArmVector());
    converged += s.converged;
    iterations += s.iterations;
    ++solves;
    benchmark::DoNotOptimize(s.q.data());
  }
  state.counters["converged"] = static_cast<double>(converged) / static_cast<double>(solves);
  state.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(solves);
}
BENCHMARK(BM_IkColdStart)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_IkColdStartNaive(benchmark::State& state) {
  ArmCase c = armCase(static_cast<int>(state.range(0)));
  std::size_t k = 0;
  long converged = 0, solves = 0;
  for (auto _ : state) {
    const model::IkSolution s = naiveIk(*c.robot, *c.data, c.targets[k++ % c.targets.size()], c.seed);
    converged += s.converged;
    ++solves;
    benchmark::DoNotOptimize(s.q.data());
  }
  state.counters["converged"] = static_cast<double>(converged) / static_cast<double>(solves);
}
BENCHMARK(BM_IkColdStartNaive)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

struct PanelCheck {
  PanelCheck() : scenario(io::loadScenario(std::string(COOPMANIP_SOURCE_DIR) + "/scenarios/four_arm_panel.yaml", {})),
                 model(scenario.loop) {}
  io::Scenario scenario;
  sim::LoopModel model;
};

void BM_CheckFourArms(benchmark::State& state) {
  PanelCheck panel;
  for (auto _ : state) {
    const sim::FeasibilityReport r = io::checkScenario(panel.scenario, panel.model);
    benchmark::DoNotOptimize(r.samples);
  }
}
BENCHMARK(BM_CheckFourArms)->Unit(benchmark::kMillisecond);

// Every sample solved afresh from the arm's initial pose: what following the path costs without continuation.
void BM_CheckFourArmsNaive(benchmark::State& state) {
  PanelCheck panel;
  sim::FeasibilityOptions options;
  const std::vector<control::DesiredState> path = sim::samplePath(panel.scenario.setpoint.trajectory, options);
  for (auto _ : state) {
    for (std::size_t i = 0; i < panel.model.world.arms.size(); ++i) {
      const model::RobotModel& robot = panel.model.controller.arms[i];
      model::RobotData data(robot);
      const ArmVector q0 = panel.model.world.arms[i].q0;
      model::update(robot, data, q0, ArmVector::Zero(robot.dof()));
      const Eigen::Isometry3d X_CG = Eigen::Isometry3d(Eigen::Translation3d(-path.front().p)) * model::graspPose(robot, data);
      for (const control::DesiredState& d : path) {
        Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
        X_WC.linear() = d.q_WO.toRotationMatrix();
        X_WC.translation() = d.p;
        const model::IkSolution s = model::solveIk(robot, data, X_WC * X_CG, q0, q0);
        benchmark::DoNotOptimize(s.q.data());
      }
    }
  }
}
BENCHMARK(BM_CheckFourArmsNaive)->Unit(benchmark::kMillisecond);

}  // namespace
