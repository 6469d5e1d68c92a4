// The control step for the two-arm scene and its naive baseline (BM_ControlStep vs BM_ControlStepNaive), and
// the closed-loop cycle (sim step + control + logging) against a bare mj_step of the same scene
// (BM_ClosedLoopCycle vs BM_BareStep). Arg 0: friction grasp, 1: weld grasp. The state is restored every
// kRestoreEvery iterations (untimed) so every batch measures the same stretch of the run.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <memory>
#include <vector>

#include "bench_scene.hpp"
#include "coopmanip/sim/closed_loop.hpp"
#include "io/run_log.hpp"
#include "io/run_summary.hpp"
#include "io/scenario.hpp"
#include "support/naive_controller.hpp"

namespace {

using namespace coopmanip;
using bench::kRestoreEvery;
using bench::Scene;
using bench::worst;

control::Measurement<2> measure(const Scene& s) {
  control::Measurement<2> in;
  for (int i = 0; i < 2; ++i) sim::armState(s.model->world, s.data->world, i, in.arms[i]);
  sim::objectState(s.model->world, s.data->world, in.object);
  in.t = s.data->world.mj->time;
  return in;
}

void BM_ControlStep(benchmark::State& state) {
  Scene s(false);
  control::Measurement<2> in = measure(s);
  control::ControlOutput<2> out;
  for (auto _ : state) {
    in.t += 0.001;
    control::step(s.model->controller, s.data->controller, in, s.data->setpoint, out);
    benchmark::DoNotOptimize(out.torques[0].data());
  }
}

void BM_ControlStepNaive(benchmark::State& state) {
  Scene s(false);
  control::Measurement<2> in = measure(s);
  for (auto _ : state) {
    in.t += 0.001;
    auto tau = test::naiveCooperativeTorques(s.model->controller, s.data->controller, in, s.data->setpoint,
                                             s.data->controller.twist_filtered,
                                             in.t - s.data->controller.cooperative_start);
    benchmark::DoNotOptimize(tau[0].data());
  }
}

void BM_ClosedLoopCycle(benchmark::State& state) {
  Scene s(state.range(0) == 1);
  const std::string path = (std::filesystem::temp_directory_path() / "coopmanip_bench_log.csv").string();
  io::CsvLog log(path);
  io::RunSummary summary;
  for (auto _ : state) {
    s.next(state);
    sim::cycle(*s.model, *s.data);
    log.append(s.data->sample);
    summary.add(s.data->sample);
  }
  state.counters["realtime_factor"] =
      benchmark::Counter(s.model->control_period, benchmark::Counter::kIsIterationInvariantRate);
}

// mj_step alone on the same motion: the recorded torques written to qfrc_applied, then one step per cycle.
void BM_BareStep(benchmark::State& state) {
  Scene s(state.range(0) == 1);
  const mjModel* m = s.model->world.mj.get();
  mjData* d = s.data->world.mj.get();
  for (auto _ : state) {
    const int k = s.next(state);
    for (int i = 0; i < 2; ++i) {
      const sim::ArmIndex& arm = s.model->world.arms[i];
      for (std::size_t j = 0; j < arm.dof.size(); ++j) d->qfrc_applied[arm.dof[j]] = s.torques[k][i][j];
    }
    for (int n = 0; n < s.model->steps_per_cycle; ++n) mj_step(m, d);
  }
}

}  // namespace

BENCHMARK(BM_ControlStep)->ComputeStatistics("max", worst);
BENCHMARK(BM_ControlStepNaive)->ComputeStatistics("max", worst);
BENCHMARK(BM_ClosedLoopCycle)->Arg(0)->Arg(1)->ComputeStatistics("max", worst);
BENCHMARK(BM_BareStep)->Arg(0)->Arg(1)->ComputeStatistics("max", worst);
