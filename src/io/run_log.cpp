#include "io/run_log.hpp"

#include <fnmatch.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "io/input_error.hpp"
#include "io/log_hdf5.hpp"

namespace coopmanip::io {

std::string_view logFormatName(LogFormat format) { return format == LogFormat::kHdf5 ? "hdf5" : "csv"; }

bool parseLogFormat(std::string_view name, LogFormat& format) {
  if (name == "csv") format = LogFormat::kCsv;
  else if (name == "hdf5") format = LogFormat::kHdf5;
  else return false;
  return true;
}

std::string logFileName(LogFormat format, int n) {
  std::string name = "log";
  if (n > 0) name.append(".").append(std::to_string(n));
  return name.append(format == LogFormat::kHdf5 ? ".h5" : ".csv");
}

// --- What goes in ------------------------------------------------------------------------------------------

namespace {

bool matches(const std::string& pattern, const std::string& name) {
  return fnmatch(pattern.c_str(), name.c_str(), 0) == 0;
}

std::string num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

// Cycles per row for a log rate: the control rate divided by it, a whole number.
long cyclesPerRow(const LogSettings& settings, double control_rate) {
  if (settings.rate == 0.0) return 1;
  const double k = control_rate / settings.rate;
  const long every = std::lround(k);
  if (!(settings.rate > 0.0) || every < 1 || std::abs(k - static_cast<double>(every)) > 1e-9 * k)
    throw InputError(settings.source, 0, "run.log_rate",
                     "expected a rate that divides the control rate (" + num(control_rate) + " Hz: " +
                         num(control_rate) + ", " + num(control_rate / 2) + ", " + num(control_rate / 10) +
                         " Hz, ...), got " + num(settings.rate));
  return every;
}

}  // namespace

LogSelection::LogSelection(const SignalSchema& cell) : schema(cell) {
  for (std::size_t c = 0; c < cell.width(); ++c) source.push_back(static_cast<int>(c));
}

LogSelection::LogSelection(const SignalSchema& cell, const LogSettings& settings, double control_rate)
    : LogSelection(cell) {
  every = cyclesPerRow(settings, control_rate);
  if (settings.signals.empty()) return;
  std::vector<char> chosen(cell.width(), 0);
  chosen[cell.column("t")] = 1;
  for (const std::string& pattern : settings.signals) {
    bool any = false;
    for (const Signal& s : cell.signals())
      for (std::size_t c = 0; c < s.columns.size(); ++c)
        if (matches(pattern, s.name) || matches(pattern, s.columns[c])) chosen[s.offset + c] = any = true;
    if (!any) {
      std::string names;
      for (const Signal& s : cell.signals())
        if (names.find(s.name + ",") == std::string::npos) names += s.name + ", ";
      throw InputError(settings.source, 0, "run.log_signals",
                       "expected signal names or column names (globs allowed: obj_*, arm.*) of this cell's "
                       "log, got '" + pattern + "', which matches none (the signals: " +
                           names.substr(0, names.size() - 2) + ")");
    }
  }
  std::vector<int> columns;
  for (std::size_t c = 0; c < chosen.size(); ++c)
    if (chosen[c]) columns.push_back(static_cast<int>(c));
  schema = cell.selectColumns(columns);
  source = columns;
}

void LogSelection::gather(const double* cell_row, double* out) const {
  for (std::size_t c = 0; c < source.size(); ++c) out[c] = cell_row[source[c]];
}

// --- CSV ---------------------------------------------------------------------------------------------------

namespace {

// One row as log.csv writes it into `out` (room for 32 characters a value): numbers to 9 significant digits,
// the columns marked in `mode_column` as the mode's name (1) or the task phase's (2). Returns the end of what
// it wrote.
char* csvRow(const double* row, std::size_t width, const std::vector<char>& mode_column, char* out, char* end) {
  for (std::size_t c = 0; c < width; ++c) {
    if (c) *out++ = ',';
    if (mode_column[c]) {
      const int k = static_cast<int>(row[c]);
      const std::string_view m = mode_column[c] == 2 ? control::taskPhaseName(static_cast<control::TaskPhase>(k))
                                                     : control::modeName(static_cast<control::Mode>(k));
      std::memcpy(out, m.data(), m.size());
      out += m.size();
    } else {
      out = std::to_chars(out, end, row[c], std::chars_format::general, 9).ptr;
    }
  }
  *out++ = '\n';
  return out;
}

class CsvFile : public LogFile {
 public:
  CsvFile(const std::string& path, const SignalSchema& schema) : width_(schema.width()) {
    file_ = std::fopen(path.c_str(), "w");
    if (!file_) throw InputError(path, 0, "", std::string("cannot create the log: ") + std::strerror(errno));
    std::string header;
    for (std::size_t i = 0; i < width_; ++i) header.append(i ? "," : "").append(schema.columns()[i]);
    header.push_back('\n');
    std::fputs(header.c_str(), file_);
    std::fflush(file_);
    mode_column_.assign(width_, 0);
    for (const Signal& s : schema.signals())
      if (s.format == Signal::Format::kMode || s.format == Signal::Format::kPhase)
        for (std::size_t c = 0; c < s.columns.size(); ++c)
          mode_column_[s.offset + c] = s.format == Signal::Format::kMode ? 1 : 2;
  }
  ~CsvFile() override { std::fclose(file_); }

  void write(const double* rows, std::size_t count) override {
    text_.resize(std::max(text_.size(), width_ * 32 * count + 1));
    char* out = text_.data();
    char* const end = text_.data() + text_.size();
    for (std::size_t r = 0; r < count; ++r) out = csvRow(rows + r * width_, width_, mode_column_, out, end);
    std::fwrite(text_.data(), 1, static_cast<std::size_t>(out - text_.data()), file_);
    std::fflush(file_);
  }

 private:
  std::FILE* file_ = nullptr;
  std::size_t width_;
  std::vector<char> mode_column_;  // per column: written as the mode's name (the schema says which)
  std::vector<char> text_;
};

}  // namespace

std::unique_ptr<LogFile> openLogFile(const std::string& path, LogFormat format, const SignalSchema& schema,
                                     const LogContext& context) {
  if (format == LogFormat::kHdf5) return openHdf5LogFile(path, schema, context);
  return std::make_unique<CsvFile>(path, schema);
}

// --- The log -----------------------------------------------------------------------------------------------

RunLog::RunLog(const std::string& path, const SignalSchema& cell, LogSelection selection, LogFormat format,
               const LogContext& context, std::size_t rows_per_chunk)
    : cell_(cell),
      selection_(std::move(selection)),
      file_(openLogFile(path, format, selection_.schema, context)),
      width_(selection_.schema.width()),
      chunk_rows_(rows_per_chunk) {
  cell_row_.resize(cell_.width());
  filling_.resize(width_ * chunk_rows_);
  writing_.resize(width_ * chunk_rows_);
  writer_ = std::thread([this] { writerLoop(); });
}

RunLog::RunLog(const std::string& path, const SignalSchema& cell, std::size_t rows_per_chunk)
    : RunLog(path, cell, LogSelection(cell), LogFormat::kCsv, {}, rows_per_chunk) {}

RunLog::~RunLog() {
  flush();
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  writer_.join();
}

void RunLog::append(const sim::Sample& s) {
  if (!selection_.keeps(cycles_++)) return;
  selection_.rowOf(cell_, s, cell_row_.data(), filling_.data() + filling_rows_ * width_);
  ++filling_rows_;
  ++rows_;
  if (filling_rows_ == chunk_rows_) {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [this] { return !pending_; });
    std::swap(filling_, writing_);
    writing_rows_ = filling_rows_;
    filling_rows_ = 0;
    pending_ = true;
    lock.unlock();
    cv_.notify_all();
  }
}

void RunLog::flush() {
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [this] { return !pending_; });
  if (filling_rows_ > 0) {
    file_->write(filling_.data(), filling_rows_);
    filling_rows_ = 0;
  }
}

void RunLog::writerLoop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return pending_ || stop_; });
    if (pending_) {
      lock.unlock();
      file_->write(writing_.data(), writing_rows_);
      lock.lock();
      pending_ = false;
      cv_.notify_all();
    } else if (stop_) {
      return;
    }
  }
}

// --- Reading back ------------------------------------------------------------------------------------------

int LogTable::column(const std::string& name) const {
  for (std::size_t c = 0; c < columns.size(); ++c)
    if (columns[c] == name) return static_cast<int>(c);
  return -1;
}

namespace {

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    out.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

LogTable readCsvLog(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot read the log");
  LogTable table;
  std::string line;
  if (!std::getline(in, line) || line.empty()) throw InputError(path, 1, "", "expected a log's header (t,...), got nothing");
  table.columns = splitCsv(line);
  table.units.assign(table.columns.size(), "");
  const int mode = table.column("mode"), phase = table.column("phase");
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = splitCsv(line);
    if (cells.size() != table.columns.size())  // a row cut off by the end of a run: the rows before it stand
      break;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      double v = 0.0;
      control::Mode m;
      control::TaskPhase p;
      if (static_cast<int>(c) == mode && control::parseMode(cells[c], m)) {
        v = static_cast<double>(m);
      } else if (static_cast<int>(c) == phase && control::parseTaskPhase(cells[c], p)) {
        v = static_cast<double>(p);
      } else {
        const auto [end, ec] = std::from_chars(cells[c].data(), cells[c].data() + cells[c].size(), v);
        if (ec != std::errc() || end != cells[c].data() + cells[c].size())
          throw InputError(path, n, table.columns[c], "expected a number, got '" + cells[c] + "'");
      }
      table.values.push_back(v);
    }
  }
  return table;
}

}  // namespace

LogTable readLog(const std::string& path) { return isHdf5File(path) ? readHdf5Log(path) : readCsvLog(path); }

std::string csvText(const LogTable& table) {
  const std::size_t width = table.columns.size();
  std::string out;
  for (std::size_t c = 0; c < width; ++c) out.append(c ? "," : "").append(table.columns[c]);
  out.push_back('\n');
  std::vector<char> mode_column(width, 0);
  if (const int mode = table.column("mode"); mode >= 0) mode_column[mode] = 1;
  std::vector<char> text(32 * width + 1);
  for (std::size_t r = 0; r < table.rows(); ++r) {
    const char* end = csvRow(table.values.data() + r * width, width, mode_column, text.data(), text.data() + text.size());
    out.append(text.data(), static_cast<std::size_t>(end - text.data()));
  }
  return out;
}

}  // namespace coopmanip::io
