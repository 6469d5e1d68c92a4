#include "coopmanip/control/safety_monitor.hpp"

#include <cmath>
#include <cstdio>

namespace coopmanip::control {

std::string_view safetyKindName(SafetyKind kind) {
  switch (kind) {
    case SafetyKind::kTorqueLimit:
      return "torque_limit";
    case SafetyKind::kJointLimit:
      return "joint_limit";
    case SafetyKind::kVelocityLimit:
      return "velocity_limit";
    case SafetyKind::kDropped:
      return "dropped";
    case SafetyKind::kNonFinite:
      return "non_finite";
    case SafetyKind::kSimulatorWarning:
      return "simulator_warning";
    case SafetyKind::kModel:
      return "model";
    case SafetyKind::kNoGrasp:
      return "no_grasp";
    case SafetyKind::kPhaseTimeout:
      return "phase_timeout";
  }
  return "?";
}

namespace {
// What each phase of a pick and place waits for, for its timeout's message.
const char* phaseWaitsFor(TaskPhase phase) {
  switch (phase) {
    case TaskPhase::kApproach: return "the hands never reached their grasps";
    case TaskPhase::kGrasp: return "the grippers never stopped on the object";
    case TaskPhase::kLoad: return "the arms never felt the object's weight";
    case TaskPhase::kLift: return "the object never reached its lift";
    case TaskPhase::kCarry: return "the object never reached the pose above its place";
    case TaskPhase::kPlace: return "the sensed load never fell: no touch-down";
    case TaskPhase::kUnload: return "the arms still feel the object's weight";
    case TaskPhase::kRelease: return "the grippers never opened";
    case TaskPhase::kRetreat: return "the hands never got back";
    case TaskPhase::kDone: break;
  }
  return "";
}

std::string format(const char* fmt, auto... args) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, fmt, args...);
  return buffer;
}
}  // namespace

template <int N>
std::optional<std::string> SafetyMonitor::slipped(const ControllerModel<N>& model, const Measurement<N>& in,
                                                  const ControlOutput<N>& out) {
  const int n = static_cast<int>(model.arms.size());
  const model::ObjectState& o = in.object;
  const Eigen::Matrix3d R_WO = o.q_WO.normalized().toRotationMatrix();
  const bool reference = !slip_reference_set_;
  slip_reference_set_ = true;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p_OG = R_WO.transpose() * (out.p_WG.col(i) - o.p_WC);
    if (reference) {
      p_OG_start_[i] = p_OG;
      z_O_start_[i] = (R_WO.transpose() * out.z_WG.col(i)).normalized();
      continue;
    }
    const Eigen::Vector3d moved = p_OG - p_OG_start_[i];
    const double slip = graspSlip(moved, z_O_start_[i]), separation = std::abs(moved.dot(z_O_start_[i]));
    if (separation > config_.max_separation)
      return format("%s lost the object: its grasp point moved %.1f mm along its squeeze, off the object's face "
                    "(limit %.1f mm)",
                    armName(model, i).c_str(), 1e3 * separation, 1e3 * config_.max_separation);
    if (slip > config_.max_slip)
      return format("%s lost the object: its grasp point slid %.1f mm on it (limit %.1f mm)",
                    armName(model, i).c_str(), 1e3 * slip, 1e3 * config_.max_slip);
  }
  return std::nullopt;
}

// A pick and place's phase that does not end in its time: what it waits for is not happening.
template <int N>
std::optional<std::string> SafetyMonitor::phaseTimedOut(const ControllerModel<N>& model, const Measurement<N>& in,
                                                        const ControlOutput<N>& out) {
  if (model.task.type != TaskType::kPickAndPlace) return std::nullopt;
  if (out.phase != phase_ || phase_since_ < 0.0) {
    phase_ = out.phase;
    phase_since_ = in.t;
  }
  const double limit = model.task.timeouts[static_cast<int>(phase_)];
  if (in.t - phase_since_ <= limit) return std::nullopt;
  return format("%s: not done in %.1f s (%s)", std::string(taskPhaseName(phase_)).c_str(), limit,
                phaseWaitsFor(phase_));
}

template <int N>
std::optional<SafetyEvent> SafetyMonitor::check(const ControllerModel<N>& model, const Measurement<N>& in,
                                                const ControlOutput<N>& out, std::string_view warning) {
  if (latched_) return std::nullopt;
  auto trip = [&](SafetyKind kind, std::string message) {
    latched_ = true;
    return std::optional<SafetyEvent>(SafetyEvent{in.t, kind, std::move(message)});
  };
  if (!warning.empty()) return trip(SafetyKind::kSimulatorWarning, std::string(warning));
  const int n = static_cast<int>(model.arms.size());
  const auto arm = [&](int i) { return armName(model, i); };
  for (int i = 0; i < n; ++i) {
    const ArmState& s = in.arms[i];
    for (int j = 0; j < s.q.size(); ++j)
      if (!std::isfinite(s.q[j]) || !std::isfinite(s.qd[j]))
        return trip(SafetyKind::kNonFinite,
                    format("%s joint %d: measured state is not finite", arm(i).c_str(), j + 1));
  }
  const model::ObjectState& o = in.object;
  if (!o.p_WC.allFinite() || !o.q_WO.coeffs().allFinite() || !o.v_WC.allFinite() || !o.w_WO.allFinite())
    return trip(SafetyKind::kNonFinite, "object: measured pose or twist is not finite");
  if (!out.model_ok)
    return trip(SafetyKind::kModel, "an arm is singular at the object or the grasp is degenerate");
  for (int i = 0; i < n; ++i) {
    const model::ArmVector& tau = out.torques[i];
    for (int j = 0; j < tau.size(); ++j) {
      if (!std::isfinite(tau[j]))
        return trip(SafetyKind::kNonFinite,
                    format("%s joint %d: commanded torque is not finite", arm(i).c_str(), j + 1));
      const double limit = std::min(config_.torque_limit, model.arms[i].torqueLimits()[j]);
      if (std::abs(tau[j]) > limit)
        return trip(SafetyKind::kTorqueLimit,
                    format("%s joint %d: commanded torque %.1f beyond the limit %.1f", arm(i).c_str(), j + 1,
                           tau[j], limit));
    }
    // The arm's joints (not its fingers, whose travel ends are where a gripper closing on nothing stops).
    const model::RobotModel& robot = model.arms[i];
    const ArmState& s = in.arms[i];
    for (int j = 0; j < robot.armDof(); ++j) {
      const double lo = robot.lowerLimits()[j], hi = robot.upperLimits()[j];
      if (s.q[j] < lo || s.q[j] > hi)
        return trip(SafetyKind::kJointLimit,
                    format("%s joint %d (%s): at %.4f, past its range [%.4f, %.4f]", arm(i).c_str(), j + 1,
                           robot.jointName(j), s.q[j], lo, hi));
      if (std::abs(s.qd[j]) > robot.velocityLimits()[j])
        return trip(SafetyKind::kVelocityLimit,
                    format("%s joint %d (%s): speed %.3f beyond its limit %.3f", arm(i).c_str(), j + 1,
                           robot.jointName(j), s.qd[j], robot.velocityLimits()[j]));
    }
    const int gripper = model.arms[i].gripperDof();
    const double drop =
        i < static_cast<int>(config_.drop_gripper_qs.size()) ? config_.drop_gripper_qs[i] : config_.drop_gripper_q;
    if (gripper >= 0 && in.arms[i].q[gripper] > drop)
      return trip(SafetyKind::kDropped,
                  format("%s dropped the object: gripper closed to %.4f (limit %.4f)", arm(i).c_str(),
                         in.arms[i].q[gripper], drop));
  }
  // A grasp that never settles: the arms cannot reach the object, or cannot hold it still.
  if (out.mode == Mode::kStabilising) {
    if (stabilising_since_ < 0.0) stabilising_since_ = in.t;
    if (in.t - stabilising_since_ > config_.stabilise_timeout)
      return trip(
          SafetyKind::kNoGrasp,
          format("the grasp did not settle in %.1f s of stabilising: can every arm reach and hold the "
                 "object?",
                 config_.stabilise_timeout));
  }
  if (std::optional<std::string> late = phaseTimedOut(model, in, out)) return trip(SafetyKind::kPhaseTimeout, *late);
  // A grasp that slides along the object has lost it, even if the gripper never closed on nothing.
  if (out.mode == Mode::kCooperative)
    if (std::optional<std::string> lost = slipped(model, in, out)) return trip(SafetyKind::kDropped, *lost);
  return std::nullopt;
}

template std::optional<SafetyEvent> SafetyMonitor::check<2>(const ControllerModel<2>&, const Measurement<2>&,
                                                            const ControlOutput<2>&, std::string_view);
template std::optional<SafetyEvent> SafetyMonitor::check<kAnyArms>(const ControllerModel<kAnyArms>&,
                                                                   const Measurement<kAnyArms>&,
                                                                   const ControlOutput<kAnyArms>&,
                                                                   std::string_view);

}  // namespace coopmanip::control
