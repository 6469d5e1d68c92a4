#pragma once

#include <CLI/CLI.hpp>

#include "io/scenario.hpp"

namespace coopmanip::app {

/// Adds `coopmanip check [SCENARIO.yaml] [--set key=value]... [--json]`: the scenario's task checked before any
/// physics (io::checkScenario): one line per failure and a verdict, or the report as JSON; exit_code gets 0
/// when feasible, 2 when not or for bad input.
void addCheckCommand(CLI::App& app, int& exit_code);

/// What `coopmanip run` does first, as run.check says: nothing (off), print the one-line verdict (warn), or
/// that and, when infeasible, every failure and false (strict: the run is refused).
bool checkBeforeRun(const io::Scenario& scenario, const sim::LoopModel& model);

}  // namespace coopmanip::app
