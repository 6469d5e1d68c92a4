#include "io/run_log.hpp"

#include <charconv>
#include <cstring>

#include "io/input_error.hpp"

namespace coopmanip::io {

CsvLog::CsvLog(const std::string& path, const SignalSchema& schema, std::size_t rows_per_chunk)
    : schema_(schema), columns_(schema.width()), chunk_rows_(rows_per_chunk) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw InputError(path, 0, "", std::string("cannot create the log: ") + std::strerror(errno));
  std::string header;
  for (std::size_t i = 0; i < columns_; ++i) header.append(i ? "," : "").append(schema_.columns()[i]);
  header.push_back('\n');
  std::fputs(header.c_str(), file_);
  mode_column_.assign(columns_, 0);
  for (const Signal& s : schema_.signals())
    if (s.format == Signal::Format::kMode)
      for (std::size_t c = 0; c < s.columns.size(); ++c) mode_column_[s.offset + c] = 1;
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
  schema_.fill(s, filling_.data() + filling_rows_ * columns_);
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
  char* out = text_.data();
  char* const end = text_.data() + text_.size();
  for (std::size_t r = 0; r < rows; ++r) {
    const double* row = chunk.data() + r * columns_;
    for (std::size_t c = 0; c < columns_; ++c) {
      if (c) *out++ = ',';
      if (mode_column_[c]) {
        const std::string_view m = control::modeName(static_cast<control::Mode>(static_cast<int>(row[c])));
        std::memcpy(out, m.data(), m.size());
        out += m.size();
      } else {
        out = std::to_chars(out, end, row[c], std::chars_format::general, 9).ptr;
      }
    }
    *out++ = '\n';
  }
  std::fwrite(text_.data(), 1, static_cast<std::size_t>(out - text_.data()), file_);
}

}  // namespace coopmanip::io
