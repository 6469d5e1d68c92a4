// The optimal internal forces for N grasps (BM_InternalForces/N: warm-started, as the controller runs it,
// each cycle's problem a little different from the last) against the same solver from zero every cycle
// (BM_InternalForcesCold/N), a general solver on the same problems (BM_InternalForcesGeneral/N: NLopt's SLSQP
// on the plain constrained form, warm-started too; tests/support/general_internal_forces.hpp), and the cost
// of setting the problem up from G (BM_InternalForceProblem/N). The grasps: N two-finger grippers pinching a
// 2 kg ring's rim (closing axes vertical) at equal angles, the object accelerating sideways and turning.

#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "coopmanip/control/internal_forces.hpp"
#include "coopmanip/grasp/grasp_matrix.hpp"
#include "support/general_internal_forces.hpp"

namespace {

using namespace coopmanip;
constexpr int kB = grasp::kBounded;

struct Ring {
  explicit Ring(int n) : G(layout(n)) {
    for (int i = 0; i < n; ++i) {
      contacts[i].has_pads = true;
      contacts[i].palm = false;
      contacts[i].torsion_radius = 2.0 / 3.0 * 0.01;
      contacts[i].half_side = 0.01;
      contacts[i].grip_max = 70.0;
      n_W[i] = Eigen::Vector3d::UnitZ();
    }
    settings.friction = 0.5;
  }
  static grasp::GraspLayout<kB> layout(int n) {
    grasp::GraspLayout<kB> l = grasp::placeholderLayout<kB>(n);
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * std::numbers::pi * i / n;
      l.p_W.col(i) = Eigen::Vector3d(0.3 * std::cos(a), 0.3 * std::sin(a), 0.02 * (i % 2));
    }
    return l;
  }
  /// Cycle k's problem: the wanted wrench turns slowly, as a carried object's does.
  void problem(long k, control::InternalForceProblem& p) {
    const double s = 0.01 * static_cast<double>(k % 100);
    model::Vector6 F;
    F << 1.0 + s, 0.5 - s, 2.0 * 9.8, 0.1, 0.2 * s, 0.05;
    control::internalForceProblem(G, F, contacts.data(), n_W.data(), p, f, m);
  }
  grasp::GraspMatrix<kB> G;
  std::array<control::GraspContact, grasp::kMaxGrasps> contacts;
  std::array<Eigen::Vector3d, grasp::kMaxGrasps> n_W;
  grasp::GraspTypes<kB>::Stacked f, m;
  control::InternalForceSettings settings;
};

/// Solves a hundred slowly changing problems in turn, from the last solution (warm) or from zero.
void solveInTurn(benchmark::State& state, bool warm) {
  Ring ring(static_cast<int>(state.range(0)));
  std::array<control::InternalForceProblem, 100> problems;
  for (long k = 0; k < 100; ++k) ring.problem(k, problems[k]);
  control::InternalForceSolution sol;
  long k = 0, iterations = 0;
  for (auto _ : state) {
    if (!warm) sol.y.setZero();
    control::solveInternalForces(ring.settings, problems[k++ % 100], sol);
    iterations += sol.iterations;
    benchmark::DoNotOptimize(sol.grip);
  }
  state.counters["newton_iterations"] = static_cast<double>(iterations) / static_cast<double>(state.iterations());
}

void BM_InternalForces(benchmark::State& state) { solveInTurn(state, true); }
void BM_InternalForcesCold(benchmark::State& state) { solveInTurn(state, false); }

void BM_InternalForcesGeneral(benchmark::State& state) {
  Ring ring(static_cast<int>(state.range(0)));
  std::array<control::InternalForceProblem, 100> problems;
  for (long k = 0; k < 100; ++k) ring.problem(k, problems[k]);
  Eigen::VectorXd x;
  long k = 0, evaluations = 0;
  double gap = 0.0;  // the dedicated solver's exact objective less the general one's, largest
  for (auto _ : state) {
    const control::InternalForceProblem& p = problems[k++ % 100];
    const test::GeneralSolution sol = test::solveInternalForcesGeneral(ring.settings, p, x);
    x.resize(p.unknowns + p.grasps);
    x << sol.y, Eigen::Map<const Eigen::VectorXd>(sol.grip.data(), p.grasps);
    evaluations += sol.evaluations;
    benchmark::DoNotOptimize(sol.grip);
  }
  control::InternalForceSolution ours;
  for (const control::InternalForceProblem& p : problems) {
    control::solveInternalForces(ring.settings, p, ours);
    const test::GeneralSolution general = test::solveInternalForcesGeneral(ring.settings, p);
    gap = std::max(gap, test::exactObjective(ring.settings, p, ours) - general.objective);
  }
  state.counters["evaluations"] = static_cast<double>(evaluations) / static_cast<double>(state.iterations());
  state.counters["dedicated_minus_general_N"] = gap;
}

void BM_InternalForceProblem(benchmark::State& state) {
  Ring ring(static_cast<int>(state.range(0)));
  control::InternalForceProblem p;
  long k = 0;
  for (auto _ : state) {
    ring.problem(k++, p);
    benchmark::DoNotOptimize(p.a);
  }
}

BENCHMARK(BM_InternalForces)->Arg(2)->Arg(3)->Arg(4)->Arg(8);
BENCHMARK(BM_InternalForcesCold)->Arg(2)->Arg(3)->Arg(4)->Arg(8);
BENCHMARK(BM_InternalForcesGeneral)->Arg(2)->Arg(3)->Arg(4)->Arg(8);
BENCHMARK(BM_InternalForceProblem)->Arg(2)->Arg(3)->Arg(4)->Arg(8);

}  // namespace
