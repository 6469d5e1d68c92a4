#include "support/run_command.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdio>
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
  // Whole or not at all: tests running in parallel processes may write and read the same file, so it is
  // written aside and renamed into place (atomic), never seen half-written.
  const fs::path p = fs::path(testing::TempDir()) / name;
  const fs::path aside = p.string() + ".part" + std::to_string(getpid());
  std::ofstream(aside) << text;
  fs::rename(aside, p);
  return p.string();
}

namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

Spawned::Spawned(const std::string& command) {
  static std::atomic<int> count{0};
  const std::string base =
      (fs::path(testing::TempDir()) / ("spawned_" + std::to_string(getpid()) + "_" + std::to_string(count++)))
          .string();
  out_ = base + ".out";
  err_ = base + ".err";
  pid_ = fork();
  if (pid_ == 0) {
    const std::string line = "exec " + command + " >" + out_ + " 2>" + err_;
    execl("/bin/sh", "sh", "-c", line.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
}

Spawned::~Spawned() {
  if (pid_ > 0) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
}

void Spawned::signal(int sig) {
  if (pid_ > 0) kill(pid_, sig);
}

int Spawned::wait() {
  if (pid_ <= 0) return -1;
  int status = 0;
  waitpid(pid_, &status, 0);
  pid_ = -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Spawned::out() const { return slurp(out_); }
std::string Spawned::err() const { return slurp(err_); }

}  // namespace coopmanip::test
