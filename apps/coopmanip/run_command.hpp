#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "io/scenario.hpp"

namespace coopmanip::app {

/// Adds `coopmanip run [SCENARIO.yaml] [--headless] [--duration S] [--out DIR] [--set key=value]... [--record
/// FILE.mp4] [--plots]`; when it runs, exit_code gets its status (0 ran clean, 2 bad input, 3 the safety
/// monitor latched during the run, 4 the video or the plots could not be made: the run's results are still
/// written).
void addRunCommand(CLI::App& app, int& exit_code);

/// The scenario (default: scenarios/two_puma_box.yaml) with its --set overrides and --duration (if > 0), and
/// the loop's models. False after printing one line "WHO: file:line: field: ..." when they cannot be made.
bool loadScenarioAndModel(const char* who, const std::string& file, const std::vector<std::string>& settings,
                          double duration, io::Scenario& scenario, std::unique_ptr<sim::LoopModel>& model);

/// Adds `--log-format csv|hdf5` (run.log_format for this run) into `format`.
void addLogFormatOption(CLI::App* cmd, std::string& format);
/// The --set settings followed by run.log_format=FORMAT when --log-format was given.
std::vector<std::string> withLogFormat(std::vector<std::string> settings, const std::string& format);

/// "20261212-091500", local time: output folder names.
std::string timestamp();

}  // namespace coopmanip::app
