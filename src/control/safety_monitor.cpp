#include "coopmanip/control/safety_monitor.hpp"

#include <cmath>
#include <cstdio>

namespace coopmanip::control {

std::string_view safetyKindName(SafetyKind kind) {
  switch (kind) {
    case SafetyKind::kTorqueLimit:
      return "torque_limit";
    case SafetyKind::kDropped:
      return "dropped";
    case SafetyKind::kNonFinite:
      return "non_finite";
    case SafetyKind::kSimulatorWarning:
      return "simulator_warning";
    case SafetyKind::kModel:
      return "model";
  }
  return "?";
}

namespace {
std::string format(const char* fmt, auto... args) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, fmt, args...);
  return buffer;
}
}  // namespace

template <int N>
std::optional<SafetyEvent> SafetyMonitor::check(const ControllerModel<N>& model, const Measurement<N>& in,
                                                const ControlOutput<N>& out, std::string_view warning) {
  if (latched_) return std::nullopt;
  auto trip = [&](SafetyKind kind, std::string message) {
    latched_ = true;
    return std::optional<SafetyEvent>(SafetyEvent{in.t, kind, std::move(message)});
  };
  if (!warning.empty()) return trip(SafetyKind::kSimulatorWarning, std::string(warning));
  for (int i = 0; i < N; ++i) {
    const ArmState& s = in.arms[i];
    for (int j = 0; j < s.q.size(); ++j)
      if (!std::isfinite(s.q[j]) || !std::isfinite(s.qd[j]))
        return trip(SafetyKind::kNonFinite,
                    format("robot %d joint %d: measured state is not finite", i + 1, j + 1));
  }
  const model::ObjectState& o = in.object;
  if (!o.p_WC.allFinite() || !o.q_WO.coeffs().allFinite() || !o.v_WC.allFinite() || !o.w_WO.allFinite())
    return trip(SafetyKind::kNonFinite, "object: measured pose or twist is not finite");
  if (!out.model_ok)
    return trip(SafetyKind::kModel, "an arm is singular at the object or the grasp is degenerate");
  for (int i = 0; i < N; ++i) {
    const model::ArmVector& tau = out.torques[i];
    for (int j = 0; j < tau.size(); ++j) {
      if (!std::isfinite(tau[j]))
        return trip(SafetyKind::kNonFinite,
                    format("robot %d joint %d: commanded torque is not finite", i + 1, j + 1));
      if (std::abs(tau[j]) > config_.torque_limit)
        return trip(SafetyKind::kTorqueLimit,
                    format("robot %d joint %d: commanded torque %.1f beyond the limit %.1f", i + 1, j + 1,
                           tau[j], config_.torque_limit));
    }
    const int gripper = model.arms[i].gripperDof();
    if (gripper >= 0 && in.arms[i].q[gripper] > config_.drop_gripper_q)
      return trip(SafetyKind::kDropped,
                  format("robot %d dropped the object: gripper closed to %.4f m (limit %.4f m)", i + 1,
                         in.arms[i].q[gripper], config_.drop_gripper_q));
  }
  // A grasp that slides along the object has lost it, even if the gripper never closed on nothing.
  if (out.mode == Mode::kCooperative && N <= kMaxGrasps) {
    const Eigen::Matrix3d R_WO = o.q_WO.normalized().toRotationMatrix();
    for (int i = 0; i < N; ++i) {
      const Eigen::Vector3d p_OG = R_WO.transpose() * (out.p_WG.col(i) - o.p_WC);
      if (!slip_reference_set_) {
        p_OG_start_[i] = p_OG;
        continue;
      }
      const double slip = (p_OG - p_OG_start_[i]).norm();
      if (slip > config_.max_slip)
        return trip(SafetyKind::kDropped,
                    format("robot %d lost the object: its grasp point slid %.1f mm on it (limit %.1f mm)",
                           i + 1, 1e3 * slip, 1e3 * config_.max_slip));
    }
    slip_reference_set_ = true;
  }
  return std::nullopt;
}

template std::optional<SafetyEvent> SafetyMonitor::check<2>(const ControllerModel<2>&, const Measurement<2>&,
                                                            const ControlOutput<2>&, std::string_view);

}  // namespace coopmanip::control
