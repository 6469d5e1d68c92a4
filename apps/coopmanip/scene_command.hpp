#pragma once

#include <CLI/CLI.hpp>

namespace coopmanip::app {

/// Adds `coopmanip scene [SCENARIO.yaml] [--set key=value]... [--export FILE.xml]`: prints the cell the
/// scenario describes (its arms, joints and the object) and, with --export, writes the world composed from it
/// as one standalone MJCF file; exit_code gets 0, or 2 for bad input or a file that cannot be written.
void addSceneCommand(CLI::App& app, int& exit_code);

}  // namespace coopmanip::app
