#include "io/run_record.hpp"

#include <filesystem>
#include <fstream>

#include "io/input_error.hpp"

namespace coopmanip::io {

namespace fs = std::filesystem;

RunRecord::RunRecord(const std::string& folder, const run::Run& run, std::string scenario_name,
                     const LogSettings& log, LogContext context)
    : folder_(folder),
      scenario_(std::move(scenario_name)),
      grasp_(sim::graspTypeName(run.model().world.grasp)),
      schema_(SignalSchema::of(run.model())),
      selection_(schema_, log, 1.0 / run.model().control_period),
      format_(log.format),
      context_(std::move(context)),
      start_(std::chrono::steady_clock::now()) {
  context_.control_rate = 1.0 / run.model().control_period;
  if (!folder.empty()) log_ = std::make_unique<RunLog>(logPath(), schema_, selection_, format_, context_);
  summary_.describeCell(run.model(), run.data());
}

std::string RunRecord::logPath() const { return (fs::path(folder_) / logFileName(format_)).string(); }

double RunRecord::wallSeconds() const {
  if (wall_at_finish_ >= 0.0) return wall_at_finish_;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void RunRecord::add(const sim::Sample& sample, const control::SafetyEvent* event) {
  if (log_) log_->append(sample);
  summary_.add(sample);
  if (event) summary_.addEvent(*event);
}

std::string RunRecord::finish() {
  if (finished_) return "";
  finished_ = true;
  wall_at_finish_ = wallSeconds();
  if (folder_.empty()) return "";
  log_.reset();  // flush and close
  const std::string json = this->json();
  const fs::path path = fs::path(folder_) / "summary.json";
  std::ofstream file(path);
  file << json;
  if (!file.flush()) return "cannot write " + path.string() + "; the summary:\n" + json;
  return "";
}

std::string RunRecord::json() const { return summary_.json(wallSeconds(), scenario_, grasp_); }

void RunRecord::report(const std::string& problem) {
  problems_.push_back(problem);
  if (on_problem) on_problem(problem);
}

void RunRecord::ended(run::Session&) {
  if (std::string problem = finish(); !problem.empty()) report(problem);
}

void RunRecord::restarted(run::Session& session) {
  try {
    startOver(session.segment(), session.current());
  } catch (const InputError& e) {  // the run so far is safe in log.N.csv: stop, do not crash
    report("cannot start a new log after the reset (" + std::string(e.what()) + "); stopping, the run so far is in " +
           logFileName(format_, session.segment()) + "\n");
    session.stop();
  }
}

void RunRecord::startOver(int n, const run::Run& run) {
  const std::string problem = finish();
  if (!folder_.empty()) {
    std::error_code ec;
    const fs::path folder(folder_);
    fs::rename(folder / logFileName(format_), folder / logFileName(format_, n), ec);
    if (problem.empty())
      fs::rename(folder / "summary.json", folder / ("summary." + std::to_string(n) + ".json"), ec);
  }
  summary_ = RunSummary();
  summary_.describeCell(run.model(), run.data());
  start_ = std::chrono::steady_clock::now();
  wall_at_finish_ = -1.0;
  if (!folder_.empty())
    log_ = std::make_unique<RunLog>(logPath(), schema_, selection_, format_, context_);  // throws InputError: the old record stays
  finished_ = false;
}

}  // namespace coopmanip::io
