#pragma once

// Running a study (io/study.hpp): one case at a time (runCase: what a batch thread, a Python call or a Dask
// task runs), results.csv in the study's folder (StudyResults: one row per case, appended as each ends, so
// that an interrupted study resumes where it stopped), the cases on several threads (runStudy), and shards
// joined into one table (mergeResults). Every case builds its own world and controller data from the study's
// scenario; the models are const while it runs.

#include <atomic>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "io/study.hpp"

namespace coopmanip::io {

/// What one case gave.
struct CaseResult {
  long index = 0;
  std::string status = "ok";  // ok | latched (the safety monitor latched) | error (it could not run)
  std::string message;        // latched: the first event; error: why
  double wall_s = 0.0;
  std::vector<std::pair<std::string, std::string>> figures;  // summary.json's figures, flattened, as text
  bool stopped = false;  // interrupted before its end: not a result, run again on resume
};

/// Runs one case of the study for its duration. `log_dir`, if not empty, gets its log.csv and summary.json
/// (created if missing). `stop`, if given, is polled every control cycle. Never throws for the case's own
/// trouble: that is its result's status.
CaseResult runCase(const Study& study, long index, const std::string& log_dir = "",
                   const std::atomic<bool>* stop = nullptr);

/// The names of summary.json's figures as results.csv has them ("tracking_rms_m",
/// "cooperative_phase.slip..."). Not the wall time, the real-time factor or what names the cell.
std::vector<std::pair<std::string, std::string>> flattenFigures(const std::string& summary_json);

/// results.csv and study.json of a study in a folder.
class StudyResults {
 public:
  /// Opens the folder's results (creating the folder and the files if missing) for this study and shard
  /// ("0/1": the whole study). Rows already there are kept and their cases count as done; a partly written
  /// last row (a crash) is dropped. Throws InputError when the folder holds another study's results.
  StudyResults(const Study& study, const std::string& folder, const std::string& shard = "0/1");

  const std::vector<std::string>& columns() const { return columns_; }
  bool done(long index) const { return rows_.count(index) > 0; }
  long rows() const { return static_cast<long>(rows_.size()); }

  /// Appends the case's row and flushes it. Not thread-safe (runStudy serialises its calls).
  void add(const CaseResult& result);

  /// Rewrites results.csv with its rows in case order.
  void finish();

  std::string path() const;  // results.csv

 private:
  const Study& study_;
  std::string folder_;
  std::vector<std::string> columns_;
  std::map<long, std::string> rows_;  // case -> its CSV line
};

struct BatchOptions {
  int jobs = 1;
  std::string out;  // the study's folder
  long shard_k = 0, shard_n = 1;
  bool keep_logs = false;  // each case's log.csv and summary.json in out/cases/<case>/
  const std::atomic<bool>* stop = nullptr;
};

struct BatchProgress {
  long done = 0, failed = 0, total = 0;  // of this run (the cases already in results.csv are not counted)
  long skipped = 0;                      // already in results.csv
  double elapsed_s = 0.0, eta_s = 0.0;
};

/// Runs the study's cases of this shard that results.csv does not have yet, on `jobs` threads, each with its
/// own world and controller data; `progress` is called (on one thread at a time) after each case. Returns the
/// last progress; `done < total` when stopped. Throws InputError for a folder that holds another study's
/// results.
BatchProgress runStudy(const Study& study, const BatchOptions& options,
                       const std::function<void(const BatchProgress&, const CaseResult&)>& progress = {});

/// Joins shards' folders into `out` (results.csv in case order, study.json). Throws InputError when a folder
/// has no study or when they are of different studies. Returns how many cases the joined table has and of how
/// many.
std::pair<long, long> mergeResults(const std::vector<std::string>& folders, const std::string& out);

/// One CSV field, quoted when it must be (RFC 4180).
std::string csvField(const std::string& text);
/// One CSV line's fields; false when it is not complete (an open quote).
bool parseCsvLine(const std::string& line, std::vector<std::string>& fields);

}  // namespace coopmanip::io
