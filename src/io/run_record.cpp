#include "io/run_record.hpp"

#include <filesystem>
#include <fstream>

namespace coopmanip::io {

namespace fs = std::filesystem;

RunRecord::RunRecord(const std::string& folder, const run::Run& run, std::string scenario_name)
    : folder_(folder),
      scenario_(std::move(scenario_name)),
      grasp_(sim::graspTypeName(run.model().world.grasp)),
      schema_(SignalSchema::of(run.model())),
      log_(std::make_unique<CsvLog>(logPath(), schema_)),
      start_(std::chrono::steady_clock::now()) {
  summary_.describeCell(run.model(), run.data());
}

std::string RunRecord::logPath() const { return (fs::path(folder_) / "log.csv").string(); }

double RunRecord::wallSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void RunRecord::add(const sim::Sample& sample, const control::SafetyEvent* event) {
  log_->append(sample);
  summary_.add(sample);
  if (event) summary_.addEvent(*event);
}

std::string RunRecord::finish() {
  if (finished_) return "";
  finished_ = true;
  log_.reset();  // flush and close
  const std::string json = summary_.json(wallSeconds(), scenario_, grasp_);
  const fs::path path = fs::path(folder_) / "summary.json";
  std::ofstream file(path);
  file << json;
  if (!file.flush()) return "cannot write " + path.string() + "; the summary:\n" + json;
  return "";
}

void RunRecord::startOver(int n, const run::Run& run) {
  const std::string problem = finish();
  std::error_code ec;
  const fs::path folder(folder_);
  fs::rename(folder / "log.csv", folder / ("log." + std::to_string(n) + ".csv"), ec);
  if (problem.empty())
    fs::rename(folder / "summary.json", folder / ("summary." + std::to_string(n) + ".json"), ec);
  summary_ = RunSummary();
  summary_.describeCell(run.model(), run.data());
  start_ = std::chrono::steady_clock::now();
  log_ = std::make_unique<CsvLog>(logPath(), schema_);  // throws InputError: the old record stays as it is
  finished_ = false;
}

}  // namespace coopmanip::io
