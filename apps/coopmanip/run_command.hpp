#pragma once

#include <CLI/CLI.hpp>

namespace coopmanip::app {

/// Adds `coopmanip run [SCENARIO.yaml] [--headless] [--duration S] [--out DIR] [--set key=value]...`; when it
/// runs, exit_code gets its status (0 ran clean, 2 bad input, 3 the safety monitor latched during the run).
void addRunCommand(CLI::App& app, int& exit_code);

}  // namespace coopmanip::app
