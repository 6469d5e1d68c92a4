#pragma once

// The task a cell does (docs/theory.md, "Pick and place"). `carry`: the object starts in the hands and follows
// the setpoint's trajectory (the controller's stabilising and cooperative modes). `pick_and_place`: the
// object starts on a support and the arms start away from it; the controller goes through the phases
//
//   approach  each grasp site to its pre-grasp (approach_distance back along its approach axis), then in
//             along it to its grasp frame; every arm under its own operational-space control, grippers open
//   grasp     the hands held, the grippers closed until every gripper joint has stopped on the object
//   load      cooperative: the object held where it lies, the arms' share of its weight ramped from 0 to 1
//             over load_time (the support's reaction the rest); the internal forces held
//   lift      up by lift_height                        carry   through the carry poses to above the place
//   place     down to place_clearance above the target, then on at place_speed (guarded), past the target,
//             until the sensed vertical load falls by place_load_fraction: the support has it (touch-down)
//   unload    the weight's share, the internal forces and the grip ramped to zero over load_time
//   release   the grippers opened                      retreat each hand back along its approach axis
//   done      the hands held where they retreated to
//
// Every transition is decided by what the controller measures (its joints, the object's pose, its wrist
// sensors), never by the simulator's contacts; the safety monitor times each phase out.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <limits>
#include <string_view>
#include <vector>

#include "coopmanip/control/trajectory.hpp"
#include "coopmanip/grasp/grasp_matrix.hpp"

namespace coopmanip::control {

enum class TaskType { kCarry, kPickAndPlace };

/// "carry", "pick_and_place"; parse returns false for anything else.
std::string_view taskTypeName(TaskType type);
bool parseTaskType(std::string_view name, TaskType& type);

enum class TaskPhase { kApproach, kGrasp, kLoad, kLift, kCarry, kPlace, kUnload, kRelease, kRetreat, kDone };
inline constexpr TaskPhase kTaskPhases[] = {TaskPhase::kApproach, TaskPhase::kGrasp,  TaskPhase::kLoad,
                                            TaskPhase::kLift,     TaskPhase::kCarry,  TaskPhase::kPlace,
                                            TaskPhase::kUnload,   TaskPhase::kRelease, TaskPhase::kRetreat,
                                            TaskPhase::kDone};
inline constexpr int kTaskPhaseCount = 10;

/// "approach", "grasp", "load", "lift", "carry", "place", "unload", "release", "retreat", "done"; parse
/// returns false for anything else. The one place phases are named.
std::string_view taskPhaseName(TaskPhase phase);
bool parseTaskPhase(std::string_view name, TaskPhase& phase);

/// Whether the object is carried by the cooperative controller in this phase (load to unload); the others
/// have every arm on its own.
inline bool cooperativePhase(TaskPhase p) { return p >= TaskPhase::kLoad && p <= TaskPhase::kUnload; }

/// A pick and place, as the controller knows it: plain data, fixed for a run.
struct PickPlaceTask {
  TaskType type = TaskType::kCarry;
  // Per arm, its grasp frame in the object's COM frame (the frame the controller measures and moves).
  std::vector<Eigen::Isometry3d> X_CG;
  // Where the object is set down: its COM and axes, world.
  Eigen::Vector3d place_p_WC = Eigen::Vector3d::Zero();
  Eigen::Quaterniond place_q_WO = Eigen::Quaterniond::Identity();
  // Poses of the object's COM between the lift and the place (world; their times are ignored: each move is
  // timed by its length and the speeds below).
  std::vector<PoseSample> carry;
  double approach_distance = 0.05;  // m: the pre-grasp, back along each grasp's approach axis (its x)
  double lift_height = 0.05;        // m: above the start, and above the place before coming down
  double load_time = 1.0;           // s: the weight's transfer in load and in unload
  double place_load_fraction = 0.1;  // touch-down: the sensed vertical load fell by this fraction
  double lift_off_height = 0.002;   // m: load also ends once the object rose this far off its support
  double hand_speed = 0.1;          // m/s: the hands' moves (approach, retreat), their mean speed
  double object_speed = 0.1;        // m/s: the object's moves (lift, carry), their mean speed
  double turn_speed = 0.5;          // rad/s: the mean rate of any move's turn
  double place_speed = 0.003;       // m/s: the place phase's guarded descent, from place_clearance above
  double place_clearance = 0.005;   // m: above the target, where the guarded descent starts
  double place_depth = 0.05;        // m: how far past the target the descent may go before it times out
  double open_force = 5.0;          // N: the grippers' opening force (approach, release, retreat)
  double hand_kp = 100.0;           // 1/s^2: each hand's operational-space pose gain when on its own
  double hand_kv = 20.0;            // 1/s
  double reach_tolerance = 0.003;   // m: a hand (the object) counts as arrived this close to its target...
  double reach_angle = 0.0175;      // rad: ...and within this angle (1 deg)
  double grasp_min_time = 0.1;      // s: the grippers close at least this long before they count as stopped
  int settle_cycles = 40;           // the grippers still this many cycles: grasped (or released)
  int touch_cycles = 10;            // the load fallen for this many cycles: touched down
  // s per phase (kTaskPhases order); a phase longer latches the safety event phase_timeout. Infinite: none.
  std::array<double, kTaskPhaseCount> timeouts = {10, 3, 5, 10, 60, 10, 5, 3, 10,
                                                  std::numeric_limits<double>::infinity()};
};

/// The object's path a pick and place plans from its COM pose at the start X_WC: up by lift_height, through
/// the carry poses to above the place, down to the place (each move timed as the controller times it; the
/// controller itself starts each move from where the object is). What the feasibility check follows.
TrajectoryConfig plannedObjectPath(const PickPlaceTask& task, const Eigen::Isometry3d& X_WC);

/// The task's progress in one run (part of the controller's data).
struct TaskState {
  static constexpr int kMaxArms = grasp::kMaxGrasps;
  TaskPhase phase = TaskPhase::kApproach;
  // s, the phase's first cycle, where its move's clock starts (NaN: the task has not started).
  double since = std::numeric_limits<double>::quiet_NaN();
  // The current move: the object's (cooperative phases) or each hand's grasp site (the others).
  TrajectoryConfig object_path;
  std::array<TrajectoryConfig, kMaxArms> hand_paths;
  Eigen::Vector3d descent_start = Eigen::Vector3d::Zero();  // place: where the guarded descent began
  Eigen::Quaterniond descent_q = Eigen::Quaterniond::Identity();
  std::array<Eigen::Isometry3d, kMaxArms> X_WG_target;  // each grasp frame at the measured object's start
  std::array<double, kMaxArms> gripper_open{};          // each gripper's opening at the start (m, rad)
  // Where the object rested when the hands arrived, before the grip pressed it onto its support: where load
  // holds it (COM, world).
  Eigen::Vector3d rest_p_WC = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rest_q_WO = Eigen::Quaterniond::Identity();
  double start_height = 0.0;  // m, the object's COM height when load began
  double load_share = 0.0;    // the arms' share of the object's weight this cycle (0 to 1)
  double force_scale = 1.0;   // the internal forces' and the grip's share this cycle (unload: to 0)
  double sensed_load = 0.0;   // N, the arms' vertical load the wrist sensors feel, low-pass filtered
  double reference_load = 0.0;  // N, what they felt when the place phase began
  double load_mark = 0.0, mark_t = 0.0;  // load: the sensed load at the last look (N, s)...
  bool load_steady = false;              // ...and whether it had stopped changing then
  int count = 0;              // consecutive cycles a transition's condition held
  bool hands_arrived = false;   // independent phases: every hand at its path's end this cycle
  bool grippers_still = false;  // ...and every gripper joint still
};

}  // namespace coopmanip::control
