// Grasp-matrix benchmarks: the closed-form O(N) solve beside a dense LU solve of the same G (the baseline,
// named
// ...Dense), for N = 2, 3, 8, 32, 128 grasps. Run with repetitions to read medians and the worst case:
//   build/bin/coopmanip_bench --benchmark_filter=Grasp --benchmark_repetitions=10 \
//       --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <Eigen/LU>
#include <algorithm>
#include <random>

#include "coopmanip/grasp/grasp_matrix.hpp"

namespace {

using namespace coopmanip::grasp;

// A seeded random layout of n grasps on a 1 m object, with a random request.
struct Problem {
  GraspLayout<kDynamic> layout;
  Eigen::Matrix<double, 6, 1> F;
  Eigen::VectorXd t, tau;
};

Problem makeProblem(int n) {
  std::mt19937_64 rng(42 + n);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  auto random = [&](Eigen::Index r, Eigen::Index c) {
    Eigen::MatrixXd M(r, c);
    for (Eigen::Index i = 0; i < M.size(); ++i) M(i) = u(rng);
    return M;
  };
  Problem p;
  p.layout.p_W = random(3, n);
  p.layout.p_WO = p.layout.p_W.rowwise().mean();
  p.layout.z_W = random(3, n);
  p.F = 10.0 * random(6, 1);
  p.t = random(memberCount(n), 1);
  p.tau = random(internalMomentCount(n), 1);
  return p;
}

double worst(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

// The wrenches for a request, geometry already known: what a controller pays per cycle after update().
void BM_GraspSolve(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Problem p = makeProblem(n);
  const GraspMatrix<kDynamic> grasp(p.layout);
  Eigen::VectorXd f(3 * n), m(3 * n);
  for (auto _ : state) {
    grasp.solve(p.F, p.t, p.tau, f, m);
    benchmark::DoNotOptimize(f.data());
    benchmark::DoNotOptimize(m.data());
  }
  state.SetComplexityN(n);
}

// Baseline: LU-factor the same dense 6N x 6N G and solve (G changes every cycle, so the factorisation is part
// of the solve).
void BM_GraspSolveDense(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Problem p = makeProblem(n);
  const Eigen::MatrixXd G = GraspMatrix<kDynamic>(p.layout).G();
  Eigen::VectorXd rhs(6 * n), fm(6 * n);
  rhs << p.F, p.t, p.tau;
  for (auto _ : state) {
    fm = G.partialPivLu().solve(rhs);
    benchmark::DoNotOptimize(fm.data());
  }
  state.SetComplexityN(n);
}

// New grasp points (members kept): directions, the brace checks and the 6x6 W_f W_f^T factor.
void BM_GraspUpdate(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Problem p = makeProblem(n);
  GraspMatrix<kDynamic> grasp(p.layout);
  Eigen::Matrix3Xd moved = p.layout.p_W;
  for (auto _ : state) {
    moved(0, 0) += 1e-9;
    grasp.update(moved, *p.layout.p_WO, *p.layout.z_W);
    benchmark::ClobberMemory();
  }
  state.SetComplexityN(n);
}

// Measured wrenches back to resultant, tensions and internal moments.
void BM_GraspDecompose(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Problem p = makeProblem(n);
  const GraspMatrix<kDynamic> grasp(p.layout);
  Eigen::VectorXd f(3 * n), m(3 * n), t, tau;
  grasp.solve(p.F, p.t, p.tau, f, m);
  Eigen::Matrix<double, 6, 1> F;
  for (auto _ : state) {
    grasp.decompose(f, m, F, t, tau);
    benchmark::DoNotOptimize(t.data());
  }
  state.SetComplexityN(n);
}

// Fixed sizes, as the two- and three-arm controllers use them: update and solve, no heap.
template <int N>
void BM_GraspUpdateSolveFixed(benchmark::State& state) {
  const Problem p = makeProblem(N);
  GraspLayout<N> layout;
  layout.p_W = p.layout.p_W;
  layout.p_WO = p.layout.p_WO;
  layout.z_W = *p.layout.z_W;
  GraspMatrix<N> grasp(layout);
  typename GraspMatrix<N>::Points moved = layout.p_W;
  const typename GraspMatrix<N>::Tensions t = p.t;
  const typename GraspMatrix<N>::InternalMoments tau = p.tau;
  typename GraspMatrix<N>::Stacked f, m;
  for (auto _ : state) {
    moved(0, 0) += 1e-9;
    grasp.update(moved, *layout.p_WO, *layout.z_W);
    grasp.solve(p.F, t, tau, f, m);
    benchmark::DoNotOptimize(f.data());
  }
}

#define GRASP_SIZES Arg(2)->Arg(3)->Arg(8)->Arg(32)->Arg(128)->Complexity()->ComputeStatistics("max", worst)
BENCHMARK(BM_GraspSolve)->GRASP_SIZES;
BENCHMARK(BM_GraspSolveDense)->GRASP_SIZES;
BENCHMARK(BM_GraspUpdate)->GRASP_SIZES;
BENCHMARK(BM_GraspDecompose)->GRASP_SIZES;
BENCHMARK(BM_GraspUpdateSolveFixed<2>)->ComputeStatistics("max", worst);
BENCHMARK(BM_GraspUpdateSolveFixed<3>)->ComputeStatistics("max", worst);

}  // namespace
