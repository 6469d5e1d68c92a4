#pragma once

// Settings that may change while a run goes on (from the web page, later Redis): the trajectory and the
// internal force setpoints. They go through the same table of checks as scenario files and --set; only the
// paths listed here are accepted live.

#include <string>
#include <vector>

#include "io/scenario.hpp"

namespace coopmanip::io {

/// The dotted paths that may change while running (a subset of scenarioFields()).
const std::vector<std::string>& livePaths();

/// Checks "path=value" and applies it to `scenario` (a copy the caller keeps in step with the loop's). Throws
/// InputError naming the field: for a path that is not live, or a value that --set would refuse.
void checkLiveSetting(Scenario& scenario, const std::string& assignment, const std::string& source);

/// The loop's side: applies an already checked "path=value" to the running loop at sim time t. A trajectory
/// change blends in over a second (control::changeTrajectory); setpoints of the internal forces step.
void applyLiveSetting(Scenario& scenario, sim::LoopData& data, const std::string& assignment, double t);

}  // namespace coopmanip::io
