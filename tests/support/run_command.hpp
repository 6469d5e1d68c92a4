#pragma once

// Runs a shell command as a user would and captures what it printed: for tests of the real binaries.

#include <string>

namespace coopmanip::test {

struct CommandResult {
  int exit_code;    // -1 if it did not exit normally
  std::string out;  // standard output
  std::string err;  // standard error
};

/// Runs `command` through /bin/sh.
CommandResult runCommand(const std::string& command);

/// A command started in the background (through /bin/sh, stdout and stderr to files), for tests that stop or
/// kill it midway.
class Spawned {
 public:
  explicit Spawned(const std::string& command);
  ~Spawned();  // SIGKILL if still running
  void signal(int sig);
  int wait();  // the exit status (-1 if killed by a signal)
  std::string out() const;
  std::string err() const;
  int pid() const { return pid_; }

 private:
  int pid_ = -1;
  std::string out_, err_;
};

/// Writes text to a file in the test's temporary folder and returns its path.
std::string writeTempFile(const std::string& name, const std::string& text);

}  // namespace coopmanip::test
