#pragma once

// log.csv of a run: one row per control cycle. Rows are copied into preallocated chunks in the control loop
// and formatted and written by a writer thread, so the loop pays for a copy, not for number formatting.

#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "coopmanip/sim/closed_loop.hpp"
#include "io/signal_schema.hpp"

namespace coopmanip::io {

class CsvLog {
 public:
  /// Opens `path` and writes the header, the schema's columns (signal_schema.hpp). Throws InputError if the
  /// file cannot be created.
  CsvLog(const std::string& path, const SignalSchema& schema, std::size_t rows_per_chunk = 1024);
  ~CsvLog();  // flushes and closes
  CsvLog(const CsvLog&) = delete;
  CsvLog& operator=(const CsvLog&) = delete;

  /// Appends one row. Allocates nothing; blocks only if the writer is a whole chunk behind.
  void append(const sim::Sample& sample);

  /// Writes everything appended so far to the file.
  void flush();

  std::size_t rows() const { return rows_; }

 private:
  void writerLoop();
  void writeChunk(const std::vector<double>& chunk, std::size_t rows);

  std::FILE* file_ = nullptr;
  SignalSchema schema_;
  std::size_t columns_;
  std::vector<char> mode_column_;  // per column: written as the mode's name (the schema says which)
  std::size_t chunk_rows_;
  std::size_t rows_ = 0;
  std::vector<double> filling_, writing_;  // the chunk being filled, the chunk being written
  std::size_t filling_rows_ = 0, writing_rows_ = 0;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool pending_ = false;  // writing_ holds rows for the writer
  bool stop_ = false;
  std::vector<char> text_;
  std::thread writer_;
};

}  // namespace coopmanip::io
