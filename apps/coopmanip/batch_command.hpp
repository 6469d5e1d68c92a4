#pragma once

#include <CLI/CLI.hpp>

namespace coopmanip::app {

/// Adds `coopmanip batch STUDY.yaml [--jobs N] [--out DIR] [--shard K/N] [--keep-logs] [--plots]` and
/// `coopmanip batch merge DIR... --out DIR`; exit_code gets 0 (the study's cases all ran, whatever each
/// gave), 2 (bad input), 4 (the plots could not be made) or 130 (stopped: rerun the same command to resume).
void addBatchCommand(CLI::App& app, int& exit_code);

}  // namespace coopmanip::app
