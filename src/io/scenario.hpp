#pragma once

// Scenarios: the YAML description of one run of the closed loop, and `--set key=value` overrides by dotted
// path. Every settable value is one field of a table (scenario.cpp) with its type, range and unit; files, the
// command line and (later) the web page and Redis all go through the same checks.

#include <optional>
#include <string>
#include <vector>

#include "coopmanip/model/inverse_kinematics.hpp"

#include "coopmanip/sim/closed_loop.hpp"
#include "io/cell_scene.hpp"
#include "io/run_log.hpp"

namespace coopmanip::io {

/// What a scenario says of an arm beyond the cell's data: its initial pose as written (the arm joints only,
/// deg), which loadScenario turns into CellArm::q0 in its model's joint order.
struct ArmSettings {
  Eigen::VectorXd initial_q_deg;
  double initial_gripper = 0.0;  // m (rad for a hinge gripper)
  Eigen::VectorXd posture_deg;   // the posture target of a redundant arm (deg; m for slides); empty: initial
  // An arm from a URDF: the grasp frame's body, position (m) and axes (rpy, deg) in that link's frame.
  std::string grasp_frame_body;
  Eigen::Vector3d grasp_frame_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d grasp_frame_rpy_deg = Eigen::Vector3d::Zero();
  bool gripper_named = false, wrist_named = false;  // gripper_joint, wrist_site given (a URDF's defaults: none)
};

/// A grasp as the scenario declares it (object.grasps), made into the object's grasp frame once the object's
/// size is known.
struct GraspDeclaration {
  std::string arm;
  std::optional<sim::ObjectFace> face;                     // face: its centre, moved by offset...
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();        // m, object axes
  Eigen::Isometry3d X_OG = Eigen::Isometry3d::Identity();  // ...else position and rpy_deg as given
  int line = 0;                                            // in the scenario file (0: --set)
};

/// An arm pose coopmanip solved (no initial_q_deg given): the best of its inverse kinematics' solutions.
struct SolvedPose {
  int arm = -1;
  std::vector<model::IkSolution> candidates;  // the distinct converged solutions, best first
  // Per candidate: 1 the arm keeps its grasp along the trajectory, 0 it cannot, -1 not looked at (the
  // candidates are followed in rank order until one can).
  std::vector<int> follows_path;
  int chosen = 0;                             // the one the cell takes (the first free of collisions)
  int seeds = 0;                              // how many seeds were tried
  const model::IkSolution& solution() const { return candidates[chosen]; }
};

/// What a scenario says of its task beyond the controller's numbers (task.*): poses of the object's frame (the
/// main shape's centre, as object.position places it), which loadScenario turns into the COM's for the
/// controller (s.loop.task).
struct TaskSettings {
  std::optional<Eigen::Isometry3d> place_WO;  // task.place: where the object is set down
  std::vector<control::PoseSample> carry;     // task.carry: poses between the lift and the place
};

/// What `coopmanip run` does with the feasibility check before it simulates (run.check).
enum class TaskCheck { kOff, kWarn, kStrict };

struct Scenario {
  std::string name = "two_puma_box";      // the file's stem
  std::string source;                     // the file it came from
  sim::Cell cell;                         // the arms and the object, as described
  std::vector<ArmSettings> arm_settings;  // per arm of the cell
  sim::LoopConfig loop;  // made from the cell by loadScenario (the composed world), gains, safety
  control::Setpoint<sim::kN> setpoint;
  double duration = 10.0;  // s of sim time
  std::vector<GraspDeclaration> grasps;  // object.grasps, as declared
  std::vector<SolvedPose> solved;        // the arms whose initial pose was solved, in arm order
  TaskCheck check = TaskCheck::kWarn;    // run.check
  TaskSettings task;                     // task.place, task.carry (the rest in loop.task)
  // controller.load_distribution as given; none: the scheme's own (the object impedance's G^+, as Wimböck and
  // Ott distribute it; the virtual linkage otherwise).
  std::optional<control::LoadDistribution> load_distribution;
  LogSettings log;                       // run.log_rate, run.log_signals, run.log_format
  std::string text;                      // the scenario file as written
  std::vector<std::string> overrides;    // the --set assignments applied to it, in order
};

/// What an HDF5 log records of the scenario: its name, its file's text and overrides (as given), the world it
/// composed (as resolved).
LogContext logContext(const Scenario& scenario);

/// One settable field: its dotted path, what it takes, and its unit.
struct ScenarioField {
  std::string path;
  std::string expected;  // "a number from 0 to 1e9 (1/s^2)", "one of: sine, hold, ..."
};

/// Every dotted path a scenario file or --set may use; an arm's own are "arms.<arm>.<key>" ("arms.robot1.
/// initial_q_deg" on the command line, a key of that arm's entry in the file's arms list).
const std::vector<ScenarioField>& scenarioFields();

/// Reads a scenario file: the cell (`arms:`, a list of 2 to 8 arms, each with its name, model file, base pose
/// and initial pose; `object:`) and any other settings (not given: the defaults; paths are relative to the
/// file), then applies `overrides` ("path=value", value in YAML: 0.2, weld, [0, 0, 0.4]), checks every arm
/// against its model and composes the world. Throws InputError naming the file and line (or "--set"), the
/// field and what it expected; an unknown path lists every allowed one.
Scenario loadScenario(const std::string& path, const std::vector<std::string>& overrides);

/// How the scenario sets up its world beyond the cell (grasp, contact and solver settings), for composeScene.
SceneOptions sceneOptions(const Scenario& scenario);

/// Applies one "path=value" to a loaded scenario, with the same checks. `source` names where it came from in
/// errors. The cell's own fields (arms.*, object.*) take effect only through loadScenario.
void applySetting(Scenario& scenario, const std::string& assignment, const std::string& source);

}  // namespace coopmanip::io
