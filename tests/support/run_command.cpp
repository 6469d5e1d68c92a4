#include "support/run_command.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace coopmanip::test {

namespace fs = std::filesystem;

CommandResult runCommand(const std::string& command) {
  // One file per call: tests run commands from several threads at once.
  static std::atomic<int> calls{0};
  const fs::path err = fs::path(testing::TempDir()) /
                       ("stderr_" + std::to_string(getpid()) + "_" + std::to_string(calls++) + ".txt");
  FILE* pipe = popen((command + " 2>" + err.string()).c_str(), "r");
  if (pipe == nullptr) return {-1, "", "popen failed"};
  std::string out;
  std::array<char, 4096> buf;
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), pipe)) out.append(buf.data(), n);
  const int status = pclose(pipe);
  std::ifstream f(err);
  std::stringstream s;
  s << f.rdbuf();
  std::error_code ec;
  fs::remove(err, ec);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out, s.str()};
}

std::string writeTempFile(const std::string& name, const std::string& text) {
  const fs::path p = fs::path(testing::TempDir()) / name;
  std::ofstream(p) << text;
  return p.string();
}

}  // namespace coopmanip::test
