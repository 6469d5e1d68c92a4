#pragma once

// What a run leaves in its folder: log.csv, one row per control cycle, and summary.json, its figures and
// safety events, written when the record is finished. One record per stretch of the run between resets
// (startOver() keeps the earlier one as log.N.csv, summary.N.json). Used by `coopmanip run`, `coopmanip sim`
// and batch runs alike.

#include <chrono>
#include <memory>
#include <string>

#include "coopmanip/run/run.hpp"
#include "io/run_log.hpp"
#include "io/run_summary.hpp"
#include "io/signal_schema.hpp"

namespace coopmanip::io {

class RunRecord {
 public:
  /// Starts log.csv in `folder` (which must exist) for the run's cell. Throws InputError when the log cannot
  /// be created.
  RunRecord(const std::string& folder, const run::Run& run, std::string scenario_name);

  /// Records one cycle (and its event, if one latched). Allocates nothing unless an event is recorded.
  void add(const sim::Sample& sample, const control::SafetyEvent* event = nullptr);

  /// Closes the log and writes summary.json. Empty when it could, else what went wrong followed by the
  /// summary's text (so that the caller can show it rather than lose it). Idempotent.
  std::string finish();
  bool finished() const { return finished_; }

  /// Finishes this record, keeps it as log.N.csv and summary.N.json, and starts a new log.csv for `run`
  /// (already reset). Throws InputError when the new log cannot be created (the old one is kept).
  void startOver(int n, const run::Run& run);

  const RunSummary& summary() const { return summary_; }
  /// Starts the wall clock of summary.json's wall_s over (when the run really starts, after its setup).
  void startClock() { start_ = std::chrono::steady_clock::now(); }
  double wallSeconds() const;  // since the record started (or startClock())
  std::string logPath() const;
  const SignalSchema& schema() const { return schema_; }

 private:
  std::string folder_, scenario_, grasp_;
  SignalSchema schema_;
  std::unique_ptr<CsvLog> log_;
  RunSummary summary_;
  std::chrono::steady_clock::time_point start_;
  bool finished_ = false;
};

}  // namespace coopmanip::io
