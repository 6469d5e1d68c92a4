#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace coopmanip::app {

/// Adds `coopmanip plot RUN_DIR [--size WxH]`: the PNG plots of a finished run, from its log.csv.
void addPlotCommand(CLI::App& app, int& exit_code);

/// Parses "WxH" (e.g. 1280x720) into width and height; false if it is not that.
bool parseSize(const std::string& text, int& width, int& height);

/// The run's scenario name from its summary.json, or the folder's name.
std::string runTitle(const std::string& run_dir);

}  // namespace coopmanip::app
