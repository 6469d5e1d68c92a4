#pragma once

#include <CLI/CLI.hpp>

namespace coopmanip::app {

/// Adds `coopmanip run [SCENARIO.yaml] [--headless] [--duration S] [--out DIR] [--set key=value]... [--record
/// FILE.mp4] [--plots]`; when it runs, exit_code gets its status (0 ran clean, 2 bad input, 3 the safety monitor
/// latched during the run, 4 the video or the plots could not be made: the run's results are still written).
void addRunCommand(CLI::App& app, int& exit_code);

}  // namespace coopmanip::app
