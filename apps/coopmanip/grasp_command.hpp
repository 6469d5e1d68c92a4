#pragma once

#include <CLI/CLI.hpp>

namespace coopmanip::app {

/// Adds `coopmanip grasp FILE.yaml [--json]`; when it runs, exit_code gets its exit status (2: bad input).
void addGraspCommand(CLI::App& app, int& exit_code);

}  // namespace coopmanip::app
