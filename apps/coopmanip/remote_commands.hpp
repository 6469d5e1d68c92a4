#pragma once

#include <CLI/CLI.hpp>

namespace coopmanip::app {

/// Adds `coopmanip sim --redis ...` (the simulation alone: sensor keys out, torque commands in, a watchdog
/// that holds the arms when the commands go stale) and `coopmanip control --redis ...` (the controller alone,
/// against those keys). Exit status: 0, 2 bad input or no Redis server, 3 (control) the safety monitor
/// latched.
void addRemoteCommands(CLI::App& app, int& exit_code);

}  // namespace coopmanip::app
