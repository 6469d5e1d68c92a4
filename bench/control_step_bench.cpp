// The control step for the two-arm scene and its naive baseline (BM_ControlStep vs BM_ControlStepNaive), the
// same step compiled for exactly two arms (BM_ControlStepFixedTwo: what a fixed-size path would gain), the
// step for cells of N gantry arms against the naive baseline for each (BM_ControlStepArms/N,
// BM_ControlStepArmsNaive/N), the three-Panda table with its posture task (BM_ControlStepPandas, ...Naive),
// each control scheme's step on the same table (BM_ControlStepSchemes/0..3, the augmented object's the baseline),
// and the closed-loop cycle (sim step + control + logging) against a bare mj_step of the same scene
// (BM_ClosedLoopCycle vs BM_BareStep). Arg 0: friction grasp, 1: weld grasp (loopScene has the rest). The state is restored every
// kRestoreEvery iterations (untimed) so every batch measures the same stretch of the run.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <filesystem>
#include <memory>
#include <vector>

#include "bench_scene.hpp"
#include "coopmanip/sim/closed_loop.hpp"
#include "io/run_log.hpp"
#include "io/run_summary.hpp"
#include "io/scenario.hpp"
#include "model/recursive_dynamics.hpp"
#include "support/gantry_cell.hpp"
#include "support/naive_controller.hpp"

namespace {

using namespace coopmanip;
using bench::kRestoreEvery;
using bench::Scene;
using bench::worst;

control::Measurement<sim::kN> measure(const Scene& s) {
  control::Measurement<sim::kN> in;
  for (int i = 0; i < 2; ++i) sim::armState(s.model->world, s.data->world, i, in.arms[i]);
  sim::objectState(s.model->world, s.data->world, in.object);
  in.t = s.data->world.mj->time;
  return in;
}

void BM_ControlStep(benchmark::State& state) {
  Scene s(false);
  control::Measurement<sim::kN> in = measure(s);
  control::ControlOutput<sim::kN> out;
  for (auto _ : state) {
    in.t += 0.001;
    control::step(s.model->controller, s.data->controller, in, s.data->setpoint, out);
    benchmark::DoNotOptimize(out.torques[0].data());
  }
}

// One PUMA twin brought to the measured state: MuJoCo's stages (Arg 0: mj_kinematics, mj_comPos, mj_crb,
// mj_fullM, mj_comVel, mj_rne) against coopmanip's own recursive pass over the same fields (Arg 1).
void BM_ArmStages(benchmark::State& state) {
  Scene s(false);
  const model::RobotModel& robot = s.model->controller.arms[0];
  model::RobotData& arm = s.data->controller.arms[0];
  std::array<double, model::kMaxArmDof * model::kMaxArmDof> M{};
  std::array<double, model::kMaxArmDof> bias{};
  for (auto _ : state) {
    if (state.range(0) == 0)
      model::updateWithMuJoCo(robot, arm);
    else
      model::detail::treeStages(robot.mj(), *robot.tree(), arm.mj.get(), M.data(), bias.data());
    benchmark::ClobberMemory();
  }
}

void BM_ControlStepNaive(benchmark::State& state) {
  Scene s(false);
  control::Measurement<sim::kN> in = measure(s);
  for (auto _ : state) {
    in.t += 0.001;
    auto tau = test::naiveCooperativeTorques(s.model->controller, s.data->controller, in, s.data->setpoint,
                                             s.data->controller.twist_filtered,
                                             in.t - s.data->controller.cooperative_start);
    benchmark::DoNotOptimize(tau[0].data());
  }
}

// The loop's controller (run-time arm count) rebuilt for exactly two arms, in the same state.
void BM_ControlStepFixedTwo(benchmark::State& state) {
  Scene s(false);
  const auto& c = s.model->controller;
  control::ControllerModel<2> model;
  for (int i = 0; i < 2; ++i) {
    const sim::CellArm& arm = s.scenario.cell.arms[i];
    model.arms.emplace_back(arm.model_file, c.arms[i].X_WB(), c.g_W, arm.names);
  }
  model.object = c.object;
  model.gains = c.gains;
  model.g_W = c.g_W;
  control::ControllerData<2> data(model);
  data.mode = s.data->controller.mode;
  data.cooperative_start = s.data->controller.cooperative_start;
  data.twist_filtered = s.data->controller.twist_filtered;
  data.last_t = s.data->controller.last_t;
  control::Setpoint<2> setpoint;
  setpoint.trajectory = s.data->setpoint.trajectory;
  setpoint.internal_tensions = s.data->setpoint.internal_tensions;
  const control::Measurement<sim::kN> any = measure(s);
  control::Measurement<2> in;
  in.t = any.t;
  in.object = any.object;
  for (int i = 0; i < 2; ++i) in.arms[i] = any.arms[i];
  control::ControlOutput<2> out;
  for (auto _ : state) {
    in.t += 0.001;
    control::step(model, data, in, setpoint, out);
    benchmark::DoNotOptimize(out.torques[0].data());
  }
}

// A gantry cell of N arms, one second into its cooperative phase.
struct GantryScene {
  explicit GantryScene(int n) : model(test::gantryCell(n)), data(model) {
    sim::reset(model, data);
    while (data.world.mj->time < 1.0) sim::cycle(model, data);
    sim::sense(model, data);
  }
  sim::LoopModel model;
  sim::LoopData data;
};

// The control step, and its naive twin, from a loop's last measurement.
void controlSteps(benchmark::State& state, const sim::LoopModel& model, sim::LoopData& data) {
  control::Measurement<sim::kN> in = data.measurement;
  control::ControlOutput<sim::kN> out;
  for (auto _ : state) {
    in.t += 0.001;
    control::step(model.controller, data.controller, in, data.setpoint, out);
    benchmark::DoNotOptimize(out.torques[0].data());
  }
}

void naiveSteps(benchmark::State& state, const sim::LoopModel& model, sim::LoopData& data) {
  control::Measurement<sim::kN> in = data.measurement;
  for (auto _ : state) {
    in.t += 0.001;
    auto tau = test::naiveCooperativeTorques(model.controller, data.controller, in, data.setpoint,
                                             data.controller.twist_filtered,
                                             in.t - data.controller.cooperative_start);
    benchmark::DoNotOptimize(tau[0].data());
  }
}

void BM_ControlStepArms(benchmark::State& state) {
  GantryScene s(static_cast<int>(state.range(0)));
  controlSteps(state, s.model, s.data);
}

void BM_ControlStepArmsNaive(benchmark::State& state) {
  GantryScene s(static_cast<int>(state.range(0)));
  naiveSteps(state, s.model, s.data);
}

// The three-Panda table (7-joint arms with their posture task), one second into its cooperative phase.
struct PandaScene {
  explicit PandaScene(const std::vector<std::string>& settings = {})
      : scenario(
            io::loadScenario(std::string(COOPMANIP_SOURCE_DIR) + "/scenarios/three_panda_table.yaml", settings)),
        model(scenario.loop),
        data(model) {
    data.setpoint = scenario.setpoint;
    sim::reset(model, data);
    while (data.world.mj->time < 1.2) sim::cycle(model, data);
    sim::sense(model, data);
  }
  io::Scenario scenario;
  sim::LoopModel model;
  sim::LoopData data;
};

void BM_ControlStepPandas(benchmark::State& state) {
  PandaScene s;
  controlSteps(state, s.model, s.data);
}

void BM_ControlStepPandasNaive(benchmark::State& state) {
  PandaScene s;
  naiveSteps(state, s.model, s.data);
}

// Each scheme's control step on the three-Panda table (docs/schemes.md), the augmented object's the baseline:
// Arg 0 augmented_object, 1 decentralized, 2 leader_follower, 3 object_impedance.
void BM_ControlStepSchemes(benchmark::State& state) {
  const std::vector<std::vector<std::string>> settings{
      {},
      {"controller.scheme=decentralized"},
      {"controller.scheme=leader_follower", "controller.kp=1000", "controller.kv=63"},
      {"controller.scheme=object_impedance"}};
  PandaScene s(settings[static_cast<std::size_t>(state.range(0))]);
  controlSteps(state, s.model, s.data);
}

// Arg 0: the friction grasp at the homework's fixed -15 N, 1: the weld grasp, 2: the friction grasp with the
// optimal internal forces, 3: Arg 0 with MuJoCo's soft friction alone (contact.stick=false: the grasps'
// static friction is what 0 costs more).
Scene loopScene(benchmark::State& state) {
  const int arg = static_cast<int>(state.range(0));
  if (arg == 2) return Scene(false, {"controller.internal_forces=optimal"});
  if (arg == 3) return Scene(false, {"contact.stick=false"});
  return Scene(arg == 1);
}

void BM_ClosedLoopCycle(benchmark::State& state) {
  Scene s = loopScene(state);
  const std::string path = (std::filesystem::temp_directory_path() / "coopmanip_bench_log.csv").string();
  io::RunLog log(path, io::SignalSchema::of(*s.model));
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

// What the log costs the run: the reference scene's closed-loop cycles with the summary and Arg 0: no log (the
// baseline), 1: log.csv of every cycle, 2: log.h5 of every cycle, 3: log.csv at 100 Hz, 4: log.h5 at 100 Hz.
// The writer thread formats and compresses on the other core; the loop pays for its row. (The file's size is
// not measured here: the scene returns to its snapshot every second, which flatters compression. Sizes are
// measured on real runs: docs/run.md, "The log".)
void BM_LoggedCycle(benchmark::State& state) {
  Scene s(false);
  const int arg = static_cast<int>(state.range(0));
  const io::SignalSchema cell = io::SignalSchema::of(*s.model);
  io::LogSettings settings;
  settings.rate = arg >= 3 ? 100.0 : 0.0;
  const bool hdf5 = arg == 2 || arg == 4;
  const std::string path =
      (std::filesystem::temp_directory_path() / (hdf5 ? "coopmanip_bench_log.h5" : "coopmanip_bench_log.csv")).string();
  std::unique_ptr<io::RunLog> log;
  if (arg > 0)
    log = std::make_unique<io::RunLog>(path, cell, io::LogSelection(cell, settings, 1000.0),
                                       hdf5 ? io::LogFormat::kHdf5 : io::LogFormat::kCsv);
  io::RunSummary summary;
  for (auto _ : state) {
    s.next(state);
    sim::cycle(*s.model, *s.data);
    if (log) log->append(s.data->sample);
    summary.add(s.data->sample);
  }
  log.reset();
  state.counters["realtime_factor"] =
      benchmark::Counter(s.model->control_period, benchmark::Counter::kIsIterationInvariantRate);
}

// The log alone, as fast as it takes rows: a second of real cycles' samples appended over and over (the time
// running on), Arg 1: log.csv,
// 2: log.h5. The append blocks when the writer thread is a chunk behind, so this is the slower of the loop's
// copy and the writer's formatting or compression per row: against BM_LoggedCycle/0 in the same run, the most
// a log could cost the loop if the writer had no core of its own.
void BM_LogAppend(benchmark::State& state) {
  Scene s(false);
  std::vector<sim::Sample> second;
  for (int k = 0; k < kRestoreEvery; ++k) {
    sim::cycle(*s.model, *s.data);
    second.push_back(s.data->sample);
  }
  const bool hdf5 = state.range(0) == 2;
  const io::SignalSchema cell = io::SignalSchema::of(*s.model);
  const std::string path =
      (std::filesystem::temp_directory_path() / (hdf5 ? "coopmanip_bench_rows.h5" : "coopmanip_bench_rows.csv")).string();
  {
    io::RunLog log(path, cell, io::LogSelection(cell), hdf5 ? io::LogFormat::kHdf5 : io::LogFormat::kCsv);
    long k = 0;
    for (auto _ : state) {
      sim::Sample& sample = second[k % kRestoreEvery];
      sample.t = 0.001 * static_cast<double>(k++);
      log.append(sample);
    }
    log.flush();
  }
  state.counters["rows_per_s"] = benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);
}

// mj_step alone on the same motion: the recorded torques written to qfrc_applied, then one step per cycle.
void BM_BareStep(benchmark::State& state) {
  Scene s = loopScene(state);
  // The model the world steps: a sticking friction grasp's own copy, with its welds as they were engaged.
  const mjModel* m = s.data->world.stick_model ? s.data->world.stick_model.get() : s.model->world.mj.get();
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

double microseconds() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double, std::micro>(clock::now().time_since_epoch()).count();
}

// Where a step's time goes: MuJoCo's own stage timers (mjcb_time set for this benchmark only) over the closed
// loop's cycles, per step in microseconds, with the contacts and solver iterations per step.
void BM_StepStages(benchmark::State& state) {
  Scene s = loopScene(state);
  mjData* d = s.data->world.mj.get();
  mjcb_time = microseconds;
  for (int t = 0; t < mjNTIMER; ++t) d->timer[t] = {0, 0};
  double contacts = 0.0, iterations = 0.0;
  long steps = 0;
  for (auto _ : state) {
    s.next(state);
    sim::cycle(*s.model, *s.data);
    contacts += d->ncon;
    iterations += d->solver_iter;
    ++steps;
  }
  mjcb_time = nullptr;
  const auto per_step = [&](int timer) {
    return d->timer[timer].number > 0 ? d->timer[timer].duration / d->timer[timer].number : 0.0;
  };
  state.counters["step_us"] = per_step(mjTIMER_STEP);
  state.counters["collision_us"] = per_step(mjTIMER_POS_COLLISION);
  state.counters["make_us"] = per_step(mjTIMER_POS_MAKE);
  state.counters["project_us"] = per_step(mjTIMER_POS_PROJECT);
  state.counters["solver_us"] = per_step(mjTIMER_CONSTRAINT);
  state.counters["position_us"] = per_step(mjTIMER_POSITION);
  state.counters["velocity_us"] = per_step(mjTIMER_VELOCITY);
  state.counters["acceleration_us"] = per_step(mjTIMER_ACCELERATION);
  state.counters["contacts"] = contacts / std::max(1L, steps);
  state.counters["iterations"] = iterations / std::max(1L, steps);
}

}  // namespace

BENCHMARK(BM_ControlStep)->ComputeStatistics("max", worst);
BENCHMARK(BM_ControlStepNaive)->ComputeStatistics("max", worst);
BENCHMARK(BM_ArmStages)->Arg(0)->Arg(1);
BENCHMARK(BM_ControlStepFixedTwo)->ComputeStatistics("max", worst);
BENCHMARK(BM_ControlStepArms)->Arg(2)->Arg(3)->Arg(4)->Arg(8)->ComputeStatistics("max", worst);
BENCHMARK(BM_ControlStepArmsNaive)->Arg(2)->Arg(3)->Arg(4)->Arg(8)->ComputeStatistics("max", worst);
BENCHMARK(BM_ControlStepPandas)->ComputeStatistics("max", worst);
BENCHMARK(BM_ControlStepPandasNaive)->ComputeStatistics("max", worst);
BENCHMARK(BM_ControlStepSchemes)->DenseRange(0, 3)->ComputeStatistics("max", worst);
BENCHMARK(BM_ClosedLoopCycle)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->ComputeStatistics("max", worst);
BENCHMARK(BM_LoggedCycle)->DenseRange(0, 4)->ComputeStatistics("max", worst);
BENCHMARK(BM_LogAppend)->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK(BM_BareStep)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->ComputeStatistics("max", worst);
BENCHMARK(BM_StepStages)->Arg(0)->Arg(1)->Arg(2)->Iterations(3000);
