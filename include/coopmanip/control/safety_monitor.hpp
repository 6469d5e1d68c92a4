#pragma once

// The safety monitor: checked every cycle before torques are sent. On the first fault it latches; the caller
// then switches the controller to its safe mode (latchSafe) and records the event.

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "coopmanip/control/cooperative_controller.hpp"

namespace coopmanip::control {

enum class SafetyKind {
  kTorqueLimit,
  kJointLimit,     // an arm joint past its position range
  kVelocityLimit,  // an arm joint faster than its speed limit
  kDropped,
  kNonFinite,
  kSimulatorWarning,
  kModel,
  kNoGrasp,
  kPhaseTimeout  // a pick and place's phase did not end in its time (task.timeout.<phase>)
};

/// "torque_limit", "joint_limit", "velocity_limit", "dropped", "non_finite", "simulator_warning", "model",
/// "no_grasp", "phase_timeout".
std::string_view safetyKindName(SafetyKind kind);

struct SafetyConfig {
  double torque_limit = 200.0;    // N m (N for slides): any commanded |Gamma| above trips
  // A gripper closed past this has lost the object (m or rad of its joint, which closes toward positive q):
  // each arm's own (drop_gripper_qs, filled from the cell), else drop_gripper_q (half the object's thickness
  // for the grippers here).
  double drop_gripper_q = 0.025;
  std::vector<double> drop_gripper_qs;
  // Set (not NaN): an arm without its own drop at this fraction of its gripper's range, from open.
  double drop_gripper_fraction = std::numeric_limits<double>::quiet_NaN();
  // A grasp point that slid this far on the object (graspSlip: object axes, since the cooperative phase
  // began, across its squeeze) has lost it; one that moved this far along its squeeze no longer presses on
  // the object's face (pads give a millimetre or two).
  double max_slip = 0.02;         // m
  double max_separation = 0.006;  // m
  double stabilise_timeout = 5.0;  // s: a grasp not stable by then never will be (the arms cannot reach or hold)
};

/// How far a grasp point slid on the object: its move in object axes (`moved_O`, since the reference) without
/// its part along the grasp's squeeze axis (`squeeze_O`, unit), where pads pressed in by a changing grip move
/// it by a millimetre or two (a Panda's fingers). The safety monitor's max_slip and the summary's
/// grasp_slip_max_m both measure this; the part along the squeeze is the separation (max_separation).
inline double graspSlip(const Eigen::Vector3d& moved_O, const Eigen::Vector3d& squeeze_O) {
  return (moved_O - moved_O.dot(squeeze_O) * squeeze_O).norm();
}

/// One latched fault.
struct SafetyEvent {
  double t = 0.0;  // s, sim time
  SafetyKind kind = SafetyKind::kTorqueLimit;
  std::string message;  // one line: what and where
};

class SafetyMonitor {
 public:
  explicit SafetyMonitor(SafetyConfig config = {}) : config_(config) {}

  /// Checks one cycle: the measurement, the torques about to be sent and whether the simulator (or a driver)
  /// warned since the last cycle (`warning`: empty if not). Returns the fault that latched this cycle, if
  /// any; once latched it returns nothing more. Allocates only when it trips.
  template <int N>
  std::optional<SafetyEvent> check(const ControllerModel<N>& model, const Measurement<N>& in,
                                   const ControlOutput<N>& out, std::string_view warning);

  bool latched() const { return latched_; }
  const SafetyConfig& config() const { return config_; }

 private:
  // The cooperative phase's slip and separation check: what a grasp that lost the object says, if one did.
  template <int N>
  std::optional<std::string> slipped(const ControllerModel<N>& model, const Measurement<N>& in,
                                     const ControlOutput<N>& out);
  // A pick and place's phase past its timeout: the event's message, if it is.
  template <int N>
  std::optional<std::string> phaseTimedOut(const ControllerModel<N>& model, const Measurement<N>& in,
                                           const ControlOutput<N>& out);
  SafetyConfig config_;
  bool latched_ = false;
  bool slip_reference_set_ = false;
  double stabilising_since_ = -1.0;                   // s, the first stabilising cycle seen
  TaskPhase phase_ = TaskPhase::kApproach;            // a pick and place's phase...
  double phase_since_ = -1.0;                         // ...since (s; -1: none seen yet)
  std::array<Eigen::Vector3d, kMaxArms> p_OG_start_;  // grasp points in object axes when cooperation began
  std::array<Eigen::Vector3d, kMaxArms> z_O_start_;   // their squeeze axes then, object axes
};

extern template std::optional<SafetyEvent> SafetyMonitor::check<2>(const ControllerModel<2>&,
                                                                   const Measurement<2>&,
                                                                   const ControlOutput<2>&, std::string_view);
extern template std::optional<SafetyEvent> SafetyMonitor::check<kAnyArms>(const ControllerModel<kAnyArms>&,
                                                                          const Measurement<kAnyArms>&,
                                                                          const ControlOutput<kAnyArms>&,
                                                                          std::string_view);

}  // namespace coopmanip::control
