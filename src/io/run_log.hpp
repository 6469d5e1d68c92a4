#pragma once

// A run's log: one row every `every` control cycles, of the signals chosen (run.log_rate, run.log_signals), in
// CSV (log.csv) or HDF5 (log.h5) (run.log_format). Rows are copied into preallocated chunks in the control loop
// and formatted, compressed and written by a writer thread, so the loop pays for a copy, not for the file; what
// is written is flushed (CSV: every chunk; HDF5: every 8192 rows, its chunk), so a run cut off keeps it.

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "coopmanip/sim/closed_loop.hpp"
#include "io/signal_schema.hpp"

namespace coopmanip::io {

enum class LogFormat { kCsv, kHdf5 };

/// "csv", "hdf5"; parse returns false for anything else.
std::string_view logFormatName(LogFormat format);
bool parseLogFormat(std::string_view name, LogFormat& format);
/// The log's file name in a run folder: "log.csv", "log.h5"; with n > 0 an earlier stretch's: "log.2.csv".
std::string logFileName(LogFormat format, int n = 0);

/// What a scenario says of its log (run.log_rate, run.log_signals, run.log_format).
struct LogSettings {
  double rate = 0.0;                 // Hz, a divisor of the control rate; 0: every cycle
  std::vector<std::string> signals;  // signal names ("object.position") or column names ("obj_x"), globs allowed
  LogFormat format = LogFormat::kCsv;
  std::string source;  // where they came from, for errors (the scenario file)
};

/// What of a cell's signals goes into its log, and how often: time always, first; then every column whose
/// name, or whose signal's name, matches one of the settings' patterns (fnmatch globs), in the schema's order.
struct LogSelection {
  /// Throws InputError naming run.log_rate (a rate that does not divide `control_rate`) or run.log_signals (a
  /// pattern that matches nothing of the schema's).
  LogSelection(const SignalSchema& cell, const LogSettings& settings, double control_rate);
  /// Every column, every cycle.
  explicit LogSelection(const SignalSchema& cell);

  SignalSchema schema;      // the log's signals, its columns numbered from 0
  std::vector<int> source;  // per log column, its column in the cell's schema
  long every = 1;           // control cycles per row

  /// Copies the chosen columns of a row of the cell's schema into `out` (schema.width() values).
  void gather(const double* cell_row, double* out) const;
  /// Whether the log keeps control cycle `cycle` (0-based): the first, and every every-th after.
  bool keeps(long cycle) const { return cycle % every == 0; }
  /// How many rows a run of `cycles` control cycles logs.
  long rowsOf(long cycles) const { return (cycles + every - 1) / every; }
  /// A kept cycle's row: `sample` in the cell's columns into `cell_row` (scratch, cell.width() values), the
  /// chosen ones into `out`. Allocates nothing.
  void rowOf(const SignalSchema& cell, const sim::Sample& sample, double* cell_row, double* out) const {
    cell.fill(sample, cell_row);
    gather(cell_row, out);
  }
};

/// What an HDF5 log records of its run beyond the signals (attributes): the scenario as given (its file's
/// text and the overrides) and as resolved (the world's MJCF the run simulated).
struct LogContext {
  std::string scenario_name, scenario_text, overrides, scene_xml;
  double control_rate = 0.0;  // Hz (a run's record sets it from the run's model)
};

/// One format's file: its header written on opening, then rows.
class LogFile {
 public:
  virtual ~LogFile() = default;
  /// Takes `count` rows of `width` values each (row-major): CSV writes and flushes them, HDF5 each time it has
  /// a whole chunk of rows (the rest when it closes).
  virtual void write(const double* rows, std::size_t count) = 0;
};

/// Opens `path` and writes the header: the schema's columns (CSV) or the table and its attributes (HDF5).
/// Throws InputError if the file cannot be created.
std::unique_ptr<LogFile> openLogFile(const std::string& path, LogFormat format, const SignalSchema& schema,
                                     const LogContext& context = {});

class RunLog {
 public:
  /// Opens the log for a cell whose rows `cell` describes; `selection` says what goes in. Throws InputError
  /// if the file cannot be created.
  RunLog(const std::string& path, const SignalSchema& cell, LogSelection selection, LogFormat format,
         const LogContext& context = {}, std::size_t rows_per_chunk = 1024);
  /// Every column, every cycle, as CSV.
  RunLog(const std::string& path, const SignalSchema& cell, std::size_t rows_per_chunk = 1024);
  ~RunLog();  // flushes and closes
  RunLog(const RunLog&) = delete;
  RunLog& operator=(const RunLog&) = delete;

  /// Takes one control cycle: a row of it every selection.every cycles (the first, then every every-th).
  /// Allocates nothing; blocks only if the writer is a whole chunk behind.
  void append(const sim::Sample& sample);

  /// Hands everything appended so far to the file: CSV writes it; HDF5 holds a last partial chunk until the
  /// log closes.
  void flush();

  std::size_t rows() const { return rows_; }
  const LogSelection& selection() const { return selection_; }

 private:
  void writerLoop();

  SignalSchema cell_;
  LogSelection selection_;
  std::unique_ptr<LogFile> file_;
  std::size_t width_;
  std::size_t chunk_rows_;
  std::size_t rows_ = 0;
  long cycles_ = 0;
  std::vector<double> cell_row_;           // one cycle in the cell's columns
  std::vector<double> filling_, writing_;  // the chunk being filled, the chunk being written
  std::size_t filling_rows_ = 0, writing_rows_ = 0;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool pending_ = false;  // writing_ holds rows for the writer
  bool stop_ = false;
  std::thread writer_;
};

/// A log read back, whatever its format: its columns, their units (empty where the file does not say) and
/// its rows (row-major; the mode as control::Mode's number).
struct LogTable {
  std::vector<std::string> columns, units;
  std::vector<double> values;
  std::size_t rows() const { return columns.empty() ? 0 : values.size() / columns.size(); }
  double at(std::size_t row, std::size_t column) const { return values[row * columns.size() + column]; }
  int column(const std::string& name) const;  // -1: none
};

/// Reads log.csv or log.h5 (by its content). Throws InputError naming the file when it is neither.
LogTable readLog(const std::string& path);
/// The table as log.csv writes it (the mode by name).
std::string csvText(const LogTable& table);

}  // namespace coopmanip::io
