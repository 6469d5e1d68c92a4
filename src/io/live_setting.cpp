#include "io/live_setting.hpp"

#include <algorithm>

#include "io/input_error.hpp"

namespace coopmanip::io {

const std::vector<std::string>& livePaths() {
  static const std::vector<std::string> paths = {"controller.internal_tension",
                                                 "controller.internal_moments",
                                                 "trajectory.type",
                                                 "trajectory.amplitude",
                                                 "trajectory.period",
                                                 "trajectory.center",
                                                 "trajectory.target"};
  return paths;
}

namespace {

std::string pathOf(const std::string& assignment) { return assignment.substr(0, assignment.find('=')); }

}  // namespace

void checkLiveSetting(Scenario& scenario, const std::string& assignment, const std::string& source) {
  const std::string path = pathOf(assignment);
  const auto& live = livePaths();
  if (std::find(live.begin(), live.end(), path) == live.end()) {
    std::string allowed;
    for (const std::string& p : live) allowed.append(allowed.empty() ? "" : ", ").append(p);
    const bool known = std::any_of(scenarioFields().begin(), scenarioFields().end(),
                                   [&](const ScenarioField& f) { return f.path == path; });
    throw InputError(
        source, 0, path,
        std::string(known ? "cannot change while running" : "unknown setting") + "; these can: " + allowed);
  }
  Scenario scratch = scenario;  // all or nothing
  applySetting(scratch, assignment, source);
  const control::TrajectoryConfig& next = scratch.setpoint.trajectory;
  const bool waypoints = next.type == control::TrajectoryType::kWaypoints;
  const bool needs_path = waypoints || next.type == control::TrajectoryType::kFile;
  const auto kind = waypoints ? control::PosePath::Kind::kWaypoints : control::PosePath::Kind::kSamples;
  if (needs_path && (!next.path || next.path->kind() != kind))
    throw InputError(source, 0, waypoints ? "trajectory.waypoints" : "trajectory.file",
                     std::string("the scenario has no ") + (waypoints ? "waypoints" : "CSV path") +
                         " to follow (give them in its file)");
  scenario = std::move(scratch);
}

void applyLiveSetting(Scenario& scenario, sim::LoopData& data, const std::string& assignment, double t) {
  applySetting(scenario, assignment, "live");
  if (pathOf(assignment).rfind("trajectory.", 0) == 0)
    control::changeTrajectory(data.controller, data.setpoint, scenario.setpoint.trajectory, t);
  data.setpoint.internal_tensions = scenario.setpoint.internal_tensions;
  data.setpoint.internal_moments = scenario.setpoint.internal_moments;
}

}  // namespace coopmanip::io
