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

/// Writes text to a file in the test's temporary folder and returns its path.
std::string writeTempFile(const std::string& name, const std::string& text);

}  // namespace coopmanip::test
