#pragma once

// The feasibility check of a scenario's task (sim::checkFeasibility) and how it reads: one line per failure,
// a one-line verdict, or JSON.

#include <string>

#include "coopmanip/sim/feasibility.hpp"
#include "io/scenario.hpp"

namespace coopmanip::io {

/// Checks the scenario's task over its duration: the grasps it declares (else where the grasp sites are at
/// the initial pose) along its trajectory, as far as the trajectory does something new (checkedSpan).
sim::FeasibilityReport checkScenario(const Scenario& scenario, const sim::LoopModel& model);

/// How much of a run of `duration` seconds the check follows (s): what the trajectory does after it, it has
/// done before or holds still. A periodic path (sine, circles) repeats after its period; a move
/// (point_to_point) and a path of poses (waypoints, file) hold still after their end; a hold is one pose. An
/// hour's run of the reference scene is checked over its 3 s period: 301 samples, not 360 001 (10 s and 300 MB).
double checkedSpan(const control::TrajectoryConfig& trajectory, double duration);

/// "feasible: 2 arms along 10.0 s at 100 Hz; least joint-limit margin 12.3 deg (left joint 5, t = 2.10 s),
/// least manipulability 0.150 (right, t = 4.00 s), peak torque 41 % of its limit (left joint 2, t = 0.80 s)",
/// or "not feasible: N problems, the first: <its line>".
std::string verdictLine(const sim::FeasibilityReport& report, const sim::LoopModel& model, double duration);

/// The report as JSON: {feasible, samples, arms: [{name, margin_deg, margin_joint, margin_t, manipulability,
/// manipulability_t, reach_error_mm, reach_error_deg, reach_t, torque_ratio, torque_joint, torque, torque_limit,
/// torque_t, jump_deg, jump_t}], failures: [{arm, t, message}]}.
std::string reportJson(const sim::FeasibilityReport& report, const sim::LoopModel& model);

}  // namespace coopmanip::io
