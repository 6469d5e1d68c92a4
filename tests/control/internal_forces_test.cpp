// The optimal internal forces: the grippers' contact models read from their arm models, the optimiser's answer
// against the cone constraints and against every nearby point (the problem is convex, so a point no
// neighbour improves on is the minimum), the infeasible and the broken problem, warm starts, no allocation.

#include "coopmanip/control/internal_forces.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "coopmanip/control/cooperative_controller.hpp"
#include "coopmanip/sim/closed_loop.hpp"
#include "support/alloc_counter.hpp"
#include "support/cell_yaml.hpp"
#include "support/general_internal_forces.hpp"
#include "support/reference_scene.hpp"

namespace {

using namespace coopmanip;
using control::InternalForceProblem;
using control::InternalForceSettings;
using control::InternalForceSolution;
using control::InternalVector;

TEST(GraspContact, APumaHoldsBetweenItsPalmAndItsFinger) {
  const model::RobotModel puma(test::sourcePath("models/puma560_gripper.xml"), Eigen::Isometry3d::Identity(),
                               Eigen::Vector3d(0, 0, -9.8));
  const control::GraspContact c = control::graspContact(puma);
  ASSERT_TRUE(c.has_pads);
  EXPECT_TRUE(c.palm);
  // The palm pad's spheres at z = 0.025 and the finger pad's at z = -0.05 of the end-effector frame: the
  // closing axis is -z, from palm to finger. Each pad's four spheres sit 0.03 m from its centre along both
  // face axes: the face tips 0.03 m from its centre, and twist is resisted at their 0.03 sqrt(2) m.
  EXPECT_NEAR((c.n_E - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(c.half_side, 0.03, 1e-12);
  EXPECT_NEAR(c.torsion_radius, 0.03 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(c.grip_max, 21.3, 1e-9) << "the gripper joint's force limit";
}

TEST(GraspContact, APandaHoldsBetweenTwoFingers) {
  const model::RobotModel panda(test::sourcePath("models/panda.xml"), Eigen::Isometry3d::Identity(),
                                Eigen::Vector3d(0, 0, -9.8));
  const control::GraspContact c = control::graspContact(panda);
  ASSERT_TRUE(c.has_pads);
  EXPECT_FALSE(c.palm);
  EXPECT_NEAR(std::abs(c.n_E.y()), 1.0, 1e-12) << "the fingers close along the hand's y axis";
  EXPECT_NEAR(c.half_side, 0.01, 1e-12) << "a box pad tips over the nearer edge of its 0.02 x 0.03 m face";
  EXPECT_NEAR(c.torsion_radius, 2.0 / 3.0 * 0.01, 1e-12) << "the pads' 0.02 m side";
  EXPECT_NEAR(c.grip_max, 70.0, 1e-9);
}

/// A problem with the real geometry of the reference scene's cooperative phase: the controller's own.
struct CarriedBox {
  CarriedBox() : scenario(test::referenceScenario({"controller.internal_forces=optimal"})), model(scenario.loop),
                 data(model) {
    data.setpoint = scenario.setpoint;
    sim::reset(model, data);
    while (data.world.mj->time < 0.6) sim::cycle(model, data);
  }
  const InternalForceProblem& problem() const { return data.controller.internal_problem; }
  const InternalForceSettings& settings() const { return model.controller.gains.optimiser; }
  io::Scenario scenario;
  sim::LoopModel model;
  sim::LoopData data;
};

double objective(const InternalForceSettings& s, const InternalForceProblem& p, const InternalVector& y) {
  double phi = 0.5 * s.weight * y.squaredNorm();
  for (int i = 0; i < p.grasps; ++i) phi += control::neededGrip(s, p, i, y);
  return phi;
}

TEST(InternalForces, EveryGraspWithinItsMarginWithTheLeastSqueeze) {
  CarriedBox box;
  const InternalForceProblem& p = box.problem();
  ASSERT_EQ(p.grasps, 2);
  ASSERT_EQ(p.unknowns, 6) << "one tension and five internal moments";
  for (double margin : {0.7, 0.4}) {
    for (double grip_min : {5.0, 0.5}) {
      InternalForceSettings s = box.settings();
      s.margin = margin;
      s.grip_min = grip_min;
      InternalForceSolution sol;
      control::solveInternalForces(s, p, sol);
      ASSERT_TRUE(sol.converged && sol.feasible) << margin << " " << grip_min;
      for (int i = 0; i < 2; ++i) {
        EXPECT_GE(sol.grip[i], control::neededGrip(s, p, i, sol.y) - 1e-9) << "grasp " << i;
        EXPECT_LE(sol.friction_use[i], margin + 1e-9) << "grasp " << i;
        EXPECT_GE(sol.grip[i], grip_min);
        EXPECT_LE(sol.grip[i], control::neededGrip(s, p, i, sol.y) + 1.5 * s.smoothing)
            << "no more than it needs: three rounded maxima, each at most half the smoothing above";
      }
      // No point nearby is better by more than the smoothing of the kinks.
      std::mt19937 rng(7);
      std::normal_distribution<double> step(0.0, 1.0);
      const double best = objective(s, p, sol.y);
      for (int k = 0; k < 300; ++k) {
        InternalVector y = sol.y;
        for (int j = 0; j < y.size(); ++j) y[j] += (k % 3 == 0 ? 1.0 : 0.05) * step(rng);
        EXPECT_GE(objective(s, p, y), best - 2 * p.grasps * s.smoothing) << "a better point at " << y.transpose();
      }
    }
  }
}

// A general solver (NLopt's SLSQP on the plain constrained form) finds no better optimum than the dedicated
// one, for the PUMAs' palm grippers and the Pandas' fingers, and its answer meets the same constraints.
void expectTheGeneralSolverAgrees(const InternalForceSettings& s, const InternalForceProblem& p) {
  InternalForceSolution sol;
  control::solveInternalForces(s, p, sol);
  const test::GeneralSolution general = test::solveInternalForcesGeneral(s, p);
  ASSERT_GT(general.status, 0) << "NLopt failed";
  for (int i = 0; i < p.grasps; ++i)
    EXPECT_GE(general.grip[i], control::neededGrip(s, p, i, general.y) - 1e-4) << "grasp " << i;
  const double ours = test::exactObjective(s, p, sol);
  EXPECT_LE(ours, general.objective + 1.5 * p.grasps * s.smoothing) << "the smoothing's cost at most";
  EXPECT_GE(ours, general.objective - 1e-3) << "no better than the optimum: the general solver stopped short";
  std::printf("%d grasps: dedicated %.4f (%d Newton iterations), general %.4f (%d evaluations)\n", p.grasps,
              ours, sol.iterations, general.objective, general.evaluations);
}

TEST(InternalForces, AGeneralSolverFindsNoBetterOptimum) {
  // A least grip of 0.5 N, and for the box a believed friction low enough that its cones bind: the grips are
  // what the loads need, not the floor. (This check found the tilt's rounding asking 3.6 N of a Panda's
  // pads.)
  CarriedBox box;
  for (const auto& [margin, friction] : {std::pair{0.7, 0.5}, std::pair{0.3, 0.05}}) {
    InternalForceSettings s = box.settings();
    s.margin = margin;
    s.friction = friction;
    s.grip_min = 0.5;
    expectTheGeneralSolverAgrees(s, box.problem());
  }
  const io::Scenario table = io::loadScenario(test::sourcePath("scenarios/three_panda_table.yaml"),
                                              {"controller.internal_forces=optimal"});
  const sim::LoopModel model(table.loop);
  sim::LoopData data(model);
  data.setpoint = table.setpoint;
  sim::reset(model, data);
  while (data.world.mj->time < 0.8) sim::cycle(model, data);
  ASSERT_EQ(data.controller.internal_problem.grasps, 3);
  InternalForceSettings s = model.controller.gains.optimiser;
  s.grip_min = 0.5;
  expectTheGeneralSolverAgrees(s, data.controller.internal_problem);
}

TEST(InternalForces, ATightGripGetsAllItsGripperHasAndSaysSo) {
  CarriedBox box;
  InternalForceProblem p = box.problem();
  const InternalForceSettings& s = box.settings();
  // A 20 N sideways load on each grasp, across the member (no tension can take it): at mu 0.5 and margin 0.7
  // it needs 28.6 N of grip, and a PUMA's gripper has 21.3 N.
  for (int i = 0; i < 2; ++i) p.a[i][0] += 20.0;
  InternalForceSolution sol;
  control::solveInternalForces(s, p, sol);
  EXPECT_FALSE(sol.feasible);
  for (int i = 0; i < 2; ++i) {
    EXPECT_DOUBLE_EQ(sol.grip[i], p.contact[i].grip_max);
    EXPECT_TRUE(std::isfinite(sol.friction_use[i]));
  }
  EXPECT_TRUE(sol.y.allFinite());
}

TEST(InternalForces, ABrokenProblemGivesTheLeastGripNeverNaN) {
  CarriedBox box;
  InternalForceProblem p = box.problem();
  p.a[1][2] = std::numeric_limits<double>::quiet_NaN();
  InternalForceSolution sol;
  control::solveInternalForces(box.settings(), p, sol);
  EXPECT_FALSE(sol.converged);
  EXPECT_TRUE(sol.y.allFinite());
  EXPECT_EQ(sol.y.norm(), 0.0);
  for (int i = 0; i < 2; ++i) EXPECT_EQ(sol.grip[i], box.settings().grip_min);
}

TEST(InternalForces, AWarmStartFinishesInAFewIterations) {
  CarriedBox box;
  InternalForceSolution cold;
  control::solveInternalForces(box.settings(), box.problem(), cold);
  InternalForceSolution warm = cold;
  control::solveInternalForces(box.settings(), box.problem(), warm);
  EXPECT_LE(warm.iterations, 2);
  EXPECT_LT((warm.y - cold.y).norm(), 1e-6);
  // The next cycles of the run: the controller's own warm start.
  int most = 0;
  for (int k = 0; k < 200; ++k) {
    sim::cycle(box.model, box.data);
    most = std::max(most, box.data.controller.internal_solution.iterations);
  }
  EXPECT_LE(most, 6) << "iterations of a warm-started cycle";
}

TEST(InternalForces, SolvingAllocatesNothing) {
  if (!test::allocationCountingAvailable()) GTEST_SKIP() << "allocations are not counted in sanitizer builds";
  CarriedBox box;
  InternalForceSolution sol;
  control::solveInternalForces(box.settings(), box.problem(), sol);  // sizes its vectors: bounded, no heap
  test::AllocationCounter counter;
  for (int k = 0; k < 50; ++k) {
    sol.y.setZero();
    control::solveInternalForces(box.settings(), box.problem(), sol);
    sim::cycle(box.model, box.data);
  }
  EXPECT_EQ(counter.count(), 0u);
}

}  // namespace
