// A study's throughput on several threads: the same 16 cases (the default scenario, 1 s each, four position
// gains by four object masses) with --jobs 1 and --jobs 2 in one run, each iteration the whole study into a
// fresh folder, against two processes running a shard each; and the memory one worker's case takes (its
// world, controller data and models).
//
//   build/bin/coopmanip_bench --benchmark_filter=Study --benchmark_repetitions=3

#include <benchmark/benchmark.h>
#include <malloc.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "coopmanip/run/run.hpp"
#include "io/scenario.hpp"
#include "io/study.hpp"
#include "io/study_run.hpp"
#include "support/scratch.hpp"

namespace {

namespace fs = std::filesystem;

const std::string& studyFile() {
  static const std::string path = [] {
    const fs::path p = coopmanip::test::scratchRoot() / "study.yaml";
    std::ofstream(p)
        << "scenario: " << COOPMANIP_SOURCE_DIR << "/scenarios/two_puma_box.yaml\nduration: 1\n"
        << "parameters:\n  controller.kp: [20, 30, 40, 50]\n  errors.object_mass: [0.9, 1.0, 1.1, 1.2]\n";
    return p.string();
  }();
  return path;
}

void BM_Study(benchmark::State& state) {
  const coopmanip::io::Study study = coopmanip::io::loadStudy(studyFile());
  const fs::path out = fs::temp_directory_path() / ("coopmanip_bench_study_out_" + std::to_string(getpid()));
  long cases = 0;
  for (auto _ : state) {
    state.PauseTiming();
    fs::remove_all(out);
    state.ResumeTiming();
    coopmanip::io::BatchOptions options;
    options.jobs = static_cast<int>(state.range(0));
    options.out = out.string();
    const coopmanip::io::BatchProgress p = coopmanip::io::runStudy(study, options);
    if (p.done != 16 || p.failed != 0) state.SkipWithError("the study did not run all 16 cases clean");
    cases += p.done;
  }
  fs::remove_all(out);
  state.counters["cases_per_s"] = benchmark::Counter(static_cast<double>(cases), benchmark::Counter::kIsRate);
}

// The same 16 cases as two processes of one shard each (fork): what two cores give two programs that share
// nothing, the ceiling --jobs 2 is held against.
void BM_StudyTwoProcesses(benchmark::State& state) {
  const coopmanip::io::Study study = coopmanip::io::loadStudy(studyFile());
  const fs::path out =
      fs::temp_directory_path() / ("coopmanip_bench_study_procs_" + std::to_string(getpid()));
  for (auto _ : state) {
    state.PauseTiming();
    fs::remove_all(out);
    state.ResumeTiming();
    pid_t children[2];
    for (long k = 0; k < 2; ++k) {
      children[k] = fork();
      if (children[k] == 0) {
        coopmanip::io::BatchOptions options;
        options.out = (out / std::to_string(k)).string();
        options.shard_k = k;
        options.shard_n = 2;
        const coopmanip::io::BatchProgress p = coopmanip::io::runStudy(study, options);
        _exit(p.done == 8 && p.failed == 0 ? 0 : 1);
      }
    }
    for (const pid_t child : children) {
      int status = 0;
      waitpid(child, &status, 0);
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) state.SkipWithError("a shard's process failed");
    }
  }
  fs::remove_all(out);
  state.counters["cases_per_s"] =
      benchmark::Counter(16.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// Heap bytes in use while one case's world, controller and run exist (what each worker adds).
void BM_StudyWorkerMemory(benchmark::State& state) {
  const coopmanip::io::Study study = coopmanip::io::loadStudy(studyFile());
  double bytes = 0.0;
  for (auto _ : state) {
    const std::size_t before = mallinfo2().uordblks;
    const coopmanip::io::Scenario scenario =
        coopmanip::io::loadScenario(study.scenario, study.overrides(study.cases[0]));
    auto model = std::make_unique<coopmanip::sim::LoopModel>(scenario.loop);
    auto run = std::make_unique<coopmanip::run::Run>(*model, scenario.setpoint, 1.0);
    run->step();
    bytes = static_cast<double>(mallinfo2().uordblks - before);
    benchmark::DoNotOptimize(run->sample());
  }
  state.counters["bytes_per_worker"] = bytes;
}

}  // namespace

BENCHMARK(BM_Study)->ArgName("jobs")->Arg(1)->Arg(2)->Iterations(1)->UseRealTime()->Unit(
    benchmark::kMillisecond);
BENCHMARK(BM_StudyTwoProcesses)->Iterations(1)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StudyWorkerMemory)->Iterations(3)->Unit(benchmark::kMillisecond);
