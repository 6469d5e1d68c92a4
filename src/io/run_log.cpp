#include "io/run_log.hpp"

#include <charconv>
#include <cstring>

#include "io/input_error.hpp"

namespace coopmanip::io {

namespace {

// prefix + number + suffix (appended, which keeps GCC 12's false -Wrestrict quiet).
std::string col(const char* prefix, int i, const std::string& suffix) {
  std::string out(prefix);
  out.append(std::to_string(i)).append(suffix);
  return out;
}

std::vector<std::string> makeColumns() {
  std::vector<std::string> c = {"t",      "mode",   "obj_x",  "obj_y", "obj_z", "obj_qw",
                                "obj_qx", "obj_qy", "obj_qz", "des_x", "des_y", "des_z"};
  for (int i = 1; i <= sim::kArms; ++i)
    for (const char* a : {"_x", "_y", "_z"}) c.push_back(col("g", i, a));
  for (int i = 1; i <= sim::kArms; ++i) {
    for (const char* a : {"_x", "_y", "_z"}) c.push_back(col("f", i, a));
    for (const char* a : {"_x", "_y", "_z"}) c.push_back(col("m", i, a));
  }
  c.push_back("tension_cmd");
  c.push_back("tension_meas");
  for (int k = 1; k <= 5; ++k) c.push_back(col("moment_cmd_", k, ""));
  for (int k = 1; k <= 5; ++k) c.push_back(col("moment_meas_", k, ""));
  for (int i = 1; i <= sim::kArms; ++i)
    for (int j = 1; j <= 7; ++j) c.push_back(col("tau", i, col("_", j, "")));
  for (int i = 1; i <= sim::kArms; ++i)
    for (int j = 1; j <= 7; ++j) c.push_back(col("q", i, col("_", j, "")));
  for (int i = 1; i <= sim::kArms; ++i) c.push_back(col("friction_use_", i, ""));
  return c;
}

constexpr int kLoggedJoints = 7;

}  // namespace

const std::vector<std::string>& logColumns() {
  static const std::vector<std::string> columns = makeColumns();
  return columns;
}

CsvLog::CsvLog(const std::string& path, std::size_t rows_per_chunk)
    : columns_(logColumns().size()), chunk_rows_(rows_per_chunk) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw InputError(path, 0, "", std::string("cannot create the log: ") + std::strerror(errno));
  std::string header;
  for (std::size_t i = 0; i < columns_; ++i) header.append(i ? "," : "").append(logColumns()[i]);
  header.push_back('\n');
  std::fputs(header.c_str(), file_);
  filling_.resize(columns_ * chunk_rows_);
  writing_.resize(columns_ * chunk_rows_);
  text_.resize(columns_ * 32 * chunk_rows_);
  writer_ = std::thread([this] { writerLoop(); });
}

CsvLog::~CsvLog() {
  flush();
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  writer_.join();
  std::fclose(file_);
}

void CsvLog::append(const sim::Sample& s) {
  double* row = filling_.data() + filling_rows_ * columns_;
  std::size_t k = 0;
  auto put = [&](double v) { row[k++] = v; };
  put(s.t);
  put(static_cast<double>(s.mode));
  for (int a = 0; a < 3; ++a) put(s.object.p_WC[a]);
  put(s.object.q_WO.w());
  put(s.object.q_WO.x());
  put(s.object.q_WO.y());
  put(s.object.q_WO.z());
  for (int a = 0; a < 3; ++a) put(s.desired.p[a]);
  for (int i = 0; i < sim::kArms; ++i)
    for (int a = 0; a < 3; ++a) put(s.grasp[i].p_WG[a]);
  for (int i = 0; i < sim::kArms; ++i) {
    for (int a = 0; a < 3; ++a) put(s.grasp[i].f_W[a]);
    for (int a = 0; a < 3; ++a) put(s.grasp[i].m_W[a]);
  }
  put(s.tension_cmd[0]);
  put(s.tension_meas[0]);
  for (int j = 0; j < 5; ++j) put(s.moments_cmd[j]);
  for (int j = 0; j < 5; ++j) put(s.moments_meas[j]);
  for (int i = 0; i < sim::kArms; ++i)
    for (int j = 0; j < kLoggedJoints; ++j) put(j < s.torques[i].size() ? s.torques[i][j] : 0.0);
  for (int i = 0; i < sim::kArms; ++i)
    for (int j = 0; j < kLoggedJoints; ++j) put(j < s.arms[i].q.size() ? s.arms[i].q[j] : 0.0);
  for (int i = 0; i < sim::kArms; ++i) put(s.grasp[i].friction_use);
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

void CsvLog::flush() {
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [this] { return !pending_; });
  if (filling_rows_ > 0) {
    writeChunk(filling_, filling_rows_);
    filling_rows_ = 0;
  }
  std::fflush(file_);
}

void CsvLog::writerLoop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return pending_ || stop_; });
    if (pending_) {
      lock.unlock();
      writeChunk(writing_, writing_rows_);
      lock.lock();
      pending_ = false;
      cv_.notify_all();
    } else if (stop_) {
      return;
    }
  }
}

void CsvLog::writeChunk(const std::vector<double>& chunk, std::size_t rows) {
  static const char* const kModes[] = {"stabilising", "cooperative", "safe"};
  char* out = text_.data();
  char* const end = text_.data() + text_.size();
  for (std::size_t r = 0; r < rows; ++r) {
    const double* row = chunk.data() + r * columns_;
    for (std::size_t c = 0; c < columns_; ++c) {
      if (c) *out++ = ',';
      if (c == 1) {
        const char* m = kModes[static_cast<int>(row[1])];
        const std::size_t n = std::strlen(m);
        std::memcpy(out, m, n);
        out += n;
      } else {
        out = std::to_chars(out, end, row[c], std::chars_format::general, 9).ptr;
      }
    }
    *out++ = '\n';
  }
  std::fwrite(text_.data(), 1, static_cast<std::size_t>(out - text_.data()), file_);
}

}  // namespace coopmanip::io
