#include "batch_command.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "io/input_error.hpp"
#include "io/plots.hpp"
#include "io/study.hpp"
#include "io/study_run.hpp"
#include "plot_command.hpp"
#include "run_command.hpp"
#include "stop_signal.hpp"

namespace coopmanip::app {

namespace {

namespace fs = std::filesystem;

struct BatchCommandOptions {
  std::string study;
  int jobs = 0;  // 0: every core
  std::string out;
  std::string shard = "0/1";
  bool keep_logs = false;
  std::string log_format;  // --log-format: each kept log's
  bool plots = false;
  std::string plot_size = "1280x720";
  std::vector<std::string> merge_dirs;
  std::string merge_out;
};

std::string clock(double s) {
  const long t = std::lround(std::max(0.0, s));
  char b[32];
  if (t >= 3600)
    std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
  else
    std::snprintf(b, sizeof b, "%ld:%02ld", t / 60, t % 60);
  return b;
}

// "K/N" with 0 <= K < N.
bool parseShard(const std::string& text, long& k, long& n) {
  const auto slash = text.find('/');
  if (slash == std::string::npos) return false;
  try {
    std::size_t a = 0, b = 0;
    k = std::stol(text.substr(0, slash), &a);
    n = std::stol(text.substr(slash + 1), &b);
    return a == slash && b == text.size() - slash - 1 && n >= 1 && k >= 0 && k < n;
  } catch (const std::exception&) {
    return false;
  }
}

// A progress bar on a terminal, a line per case otherwise.
void printProgress(bool tty, const io::BatchProgress& p, const io::CaseResult& r) {
  if (tty) {
    const int w = 30, filled = p.total ? static_cast<int>(w * p.done / p.total) : w;
    std::fprintf(stderr, "\r[%.*s%*s] %ld/%ld cases, %ld failed, %s elapsed, ETA %s ", filled,
                 "##############################", w - filled, "", p.done, p.total, p.failed,
                 clock(p.elapsed_s).c_str(), clock(p.eta_s).c_str());
  } else {
    std::fprintf(stderr, "case %ld: %s%s%s (%.2f s); %ld/%ld done, %ld failed, ETA %s\n", r.index,
                 r.status.c_str(), r.message.empty() ? "" : ": ", r.message.c_str(), r.wall_s, p.done, p.total,
                 p.failed, clock(p.eta_s).c_str());
  }
  std::fflush(stderr);
}

// --shard, --plot-size and the study file; false after saying which is wrong.
bool readBatchInput(const BatchCommandOptions& o, io::BatchOptions& options, int& width, int& height,
                    io::Study& study) {
  if (!parseShard(o.shard, options.shard_k, options.shard_n)) {
    std::cerr << "coopmanip batch: --shard: expected K/N with 0 <= K < N (every N-th case from the K-th), got '"
              << o.shard << "'\n";
    return false;
  }
  if (o.plots && !parseSize(o.plot_size, width, height)) {
    std::cerr << "coopmanip batch: --plot-size: expected WIDTHxHEIGHT such as 1280x720, got '" << o.plot_size
              << "'\n";
    return false;
  }
  try {
    study = io::loadStudy(o.study);
    study.settings = withLogFormat(study.settings, o.log_format);
  } catch (const io::InputError& e) {
    std::cerr << "coopmanip batch: " << e.what() << "\n";
    return false;
  }
  return true;
}

int runBatch(const BatchCommandOptions& o) {
  io::BatchOptions options;
  int width = 0, height = 0;
  io::Study study;
  if (!readBatchInput(o, options, width, height, study)) return 2;
  options.jobs = o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  options.out = o.out.empty() ? (fs::path("results") / study.name).string() : o.out;
  options.keep_logs = o.keep_logs;
  StopOnSignal stop;  // Ctrl-C: the cases under way stop, every row written stays; the same command resumes
  options.stop = stop.flagPointer();

  const long shard_cases = static_cast<long>(io::shardCases(study, options.shard_k, options.shard_n).size());
  std::printf("coopmanip batch: %s, %zu cases%s of %.1f s each, %d jobs; results in %s\n", study.name.c_str(),
              study.cases.size(),
              options.shard_n > 1 ? (", shard " + o.shard + ": " + std::to_string(shard_cases)).c_str() : "",
              study.duration, options.jobs, options.out.c_str());
  std::fflush(stdout);
  const bool tty = isatty(STDERR_FILENO);
  io::BatchProgress last;
  try {
    last = io::runStudy(study, options,
                        [tty](const io::BatchProgress& p, const io::CaseResult& r) { printProgress(tty, p, r); });
  } catch (const io::InputError& e) {
    if (tty) std::fputc('\n', stderr);
    std::cerr << "coopmanip batch: " << e.what() << "\n";
    return 2;
  }
  if (tty && last.total > 0) std::fputc('\n', stderr);
  if (last.skipped > 0) std::printf("%ld cases were in results.csv already: not run again\n", last.skipped);
  std::printf("%ld cases run in %s (%ld latched or failed); results: %s\n", last.done,
              clock(last.elapsed_s).c_str(), last.failed, (fs::path(options.out) / "results.csv").c_str());
  if (last.done < last.total) {
    std::printf("stopped with %ld of %ld cases to go; the same command resumes\n", last.total - last.done,
                last.total);
    return 130;
  }
  if (o.plots) {
    try {
      const auto files = io::writeStudyPlots(options.out, width, height);
      std::printf("plots: %zu images in %s\n", files.size(), (fs::path(options.out) / "plots").c_str());
    } catch (const io::PlotError& e) {
      std::cerr << "coopmanip batch: --plots: " << e.what() << "\n";
      return 4;
    }
  }
  return 0;
}

int runMerge(const BatchCommandOptions& o) {
  try {
    const auto [have, of] = io::mergeResults(o.merge_dirs, o.merge_out);
    std::printf("merged %zu folders: %ld of %ld cases in %s\n", o.merge_dirs.size(), have, of,
                (fs::path(o.merge_out) / "results.csv").c_str());
    if (have < of) std::printf("%ld cases are missing: a shard has not finished\n", of - have);
  } catch (const io::InputError& e) {
    std::cerr << "coopmanip batch merge: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

}  // namespace

void addBatchCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<BatchCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "batch",
      "Run a study: a scenario's cases with settings varied, on every core; one results.csv row per case");
  cmd->add_option("study", o->study, "Study file (YAML; docs/studies.md)")->check(CLI::ExistingFile);
  cmd->add_option("--jobs,-j", o->jobs, "Cases run at once; default: every core")->check(CLI::Range(1, 1024));
  cmd->add_option(
      "--out", o->out,
      "Study folder; default: results/<study>. Rerunning into it runs only the cases not there yet");
  cmd->add_option(
      "--shard", o->shard,
      "Run every N-th case from the K-th (0-based): one shard of a cluster's job array; default 0/1");
  cmd->add_flag("--keep-logs", o->keep_logs,
                "Keep each case's log (log.csv or log.h5) and summary.json in DIR/cases/<case>/");
  addLogFormatOption(cmd, o->log_format);
  cmd->add_flag("--plots", o->plots, "Plot every figure against each parameter (gnuplot): DIR/plots/*.png");
  cmd->add_option("--plot-size", o->plot_size, "Plot size WIDTHxHEIGHT; default 1280x720");
  CLI::App* merge = cmd->add_subcommand("merge", "Join shards' folders into one results.csv");
  merge->add_option("dirs", o->merge_dirs, "The shards' folders")->required()->check(CLI::ExistingDirectory);
  merge->add_option("--out", o->merge_out, "Folder of the joined study")->required();
  merge->callback([o, &exit_code] { exit_code = runMerge(*o); });
  cmd->callback([o, cmd, merge, &exit_code] {
    if (merge->parsed()) return;
    if (o->study.empty()) {
      std::cerr << "coopmanip batch: study: expected a study file (or: batch merge DIR... --out DIR)\n";
      exit_code = 2;
      return;
    }
    exit_code = runBatch(*o);
  });
}

}  // namespace coopmanip::app
