#pragma once

// What a run leaves in its folder: its log (log.csv or log.h5, of the signals and at the rate its settings
// choose: run_log.hpp) and summary.json, its figures and safety events from every cycle, written when the
// record is finished. One record per stretch of the run between resets (startOver() keeps the earlier one as
// log.N.csv or log.N.h5, summary.N.json). Without a folder it keeps the summary only
// (a batch case whose log is not kept, the Python module). A run session's observer: `coopmanip run`,
// `coopmanip sim`, batch cases and Python record through it alike.

#include <chrono>
#include <memory>
#include <functional>
#include <string>
#include <vector>

#include "coopmanip/run/session.hpp"
#include "io/run_log.hpp"
#include "io/run_summary.hpp"
#include "io/signal_schema.hpp"

namespace coopmanip::io {

class RunRecord : public run::Observer {
 public:
  /// Starts the log in `folder` (which must exist) for the run's cell, as `log` says; an empty folder: the
  /// summary only. Throws InputError when the log cannot be created or its settings do not fit the cell (a
  /// rate that does not divide the control rate, a signal it does not have).
  RunRecord(const std::string& folder, const run::Run& run, std::string scenario_name, const LogSettings& log = {},
            LogContext context = {});

  // As a session's observer: the clock starts with the session, every cycle is added, a stretch's end
  // finishes the record, a reset starts it over (a log that cannot be started stops the session).
  void started(run::Session&) override { startClock(); }
  void stepped(run::Session& session, const control::SafetyEvent* event) override {
    add(session.sample(), event);
  }
  void ended(run::Session&) override;
  void restarted(run::Session& session) override;
  /// What could not be written, in order (each as finish() returns it); told at once through on_problem.
  const std::vector<std::string>& problems() const { return problems_; }
  std::function<void(const std::string&)> on_problem;

  /// Records one cycle (and its event, if one latched). Allocates nothing unless an event is recorded.
  void add(const sim::Sample& sample, const control::SafetyEvent* event = nullptr);

  /// Closes the log and writes summary.json. Empty when it could, else what went wrong followed by the
  /// summary's text (so that the caller can show it rather than lose it). Idempotent.
  std::string finish();
  bool finished() const { return finished_; }

  /// Finishes this record, keeps it as log.N.csv (.h5) and summary.N.json, and starts a new log for `run`
  /// (already reset). Throws InputError when the new log cannot be created (the old one is kept).
  void startOver(int n, const run::Run& run);

  const RunSummary& summary() const { return summary_; }
  /// summary.json's text as it is now (wall time up to finish(), or now).
  std::string json() const;
  /// Starts the wall clock of summary.json's wall_s over (when the run really starts, after its setup).
  void startClock() { start_ = std::chrono::steady_clock::now(); }
  double wallSeconds() const;  // since the record started (or startClock())
  std::string logPath() const;
  const SignalSchema& schema() const { return schema_; }  // the cell's signals, every one
  const LogSelection& logSelection() const { return selection_; }  // what of them the log keeps, how often

 private:
  std::string folder_, scenario_, grasp_;
  SignalSchema schema_;
  LogSelection selection_;
  LogFormat format_;
  LogContext context_;
  std::unique_ptr<RunLog> log_;
  RunSummary summary_;
  std::chrono::steady_clock::time_point start_;
  bool finished_ = false;
  double wall_at_finish_ = -1.0;
  std::vector<std::string> problems_;
  void report(const std::string& problem);
};

}  // namespace coopmanip::io
