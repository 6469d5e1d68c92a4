#include "coopmanip/control/cooperative_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "coopmanip/grasp/grasp_error.hpp"

namespace coopmanip::control {

using model::ArmVector;
using model::Vector6;

std::string_view modeName(Mode mode) {
  switch (mode) {
    case Mode::kStabilising: return "stabilising";
    case Mode::kCooperative: return "cooperative";
    case Mode::kSafe: return "safe";
  }
  return "?";
}

namespace {

template <int N>
grasp::GraspLayout<N> placeholderLayout(int n) {
  // Any valid geometry: the real one arrives with the first measurement.
  grasp::GraspLayout<N> layout;
  layout.p_W.resize(3, n);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * 3.141592653589793 * i / n;
    layout.p_W.col(i) = Eigen::Vector3d(std::cos(a), std::sin(a), n > 3 ? 0.3 * (i % 2) : 0.0);
  }
  return layout;
}

bool finite(const ArmState& s) { return s.q.allFinite() && s.qd.allFinite(); }

template <int N>
bool finite(const Measurement<N>& in) {
  for (const ArmState& arm : in.arms)
    if (!finite(arm)) return false;
  const model::ObjectState& o = in.object;
  return std::isfinite(in.t) && o.p_WC.allFinite() && o.q_WO.coeffs().allFinite() && o.v_WC.allFinite() &&
         o.w_WO.allFinite();
}

// Rotation vector taking the measured orientation to the desired one, world axes (rad).
Eigen::Vector3d orientationError(const Eigen::Quaterniond& q_desired, const Eigen::Quaterniond& q_measured) {
  Eigen::Quaterniond q_err = q_desired * q_measured.normalized().conjugate();
  if (q_err.w() < 0.0) q_err.coeffs() = -q_err.coeffs();
  const double s = q_err.vec().norm();
  if (s < 1e-12) return 2.0 * q_err.vec();
  return (2.0 * std::atan2(s, q_err.w()) / s) * q_err.vec();
}

// The safe controller for one arm at its current model state: gravity minus joint damping, clamped.
void safeTorques(const ControllerGains& gains, const model::RobotModel& robot, const model::RobotData& data,
                 ArmVector& tau) {
  model::multiplyMass(robot, data, data.qd, tau);
  tau = data.g - gains.safe_damping * tau;
  tau = tau.cwiseMax(-gains.torque_limit).cwiseMin(gains.torque_limit);
}

void addGripperForce(const ControllerGains& gains, const model::RobotModel& robot, ArmVector& tau) {
  if (robot.gripperDof() >= 0) tau[robot.gripperDof()] += gains.gripper_force;
}

}  // namespace

template <int N>
ControllerData<N>::ControllerData(const ControllerModel<N>& model)
    : grasp(placeholderLayout<N>(static_cast<int>(model.arms.size()))) {
  if (static_cast<int>(model.arms.size()) != N)
    throw model::ModelError("the controller is built for " + std::to_string(N) + " arms, the model has " +
                            std::to_string(model.arms.size()));
  arms.reserve(N);
  for (int i = 0; i < N; ++i) {
    arms.emplace_back(model.arms[i]);
    const int n = model.arms[i].dof();
    last_good[i].q.setZero(n);
    last_good[i].qd.setZero(n);
  }
}

template <int N>
void step(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
          const Setpoint<N>& setpoint, ControlOutput<N>& out) {
  const bool in_finite = finite(in);
  out.mode = data.mode;
  for (int i = 0; i < N; ++i) {
    if (finite(in.arms[i])) data.last_good[i] = in.arms[i];
    model::update(model.arms[i], data.arms[i], in.arms[i].q, in.arms[i].qd);
  }
  out.model_ok = true;
  const model::ObjectState& obj = in.object;
  for (int i = 0; i < N; ++i) {
    const Eigen::Isometry3d X_WG = model::graspPose(model.arms[i], data.arms[i]);
    out.p_WG.col(i) = X_WG.translation();
    out.z_WG.col(i) = X_WG.linear().col(2);
  }

  if (data.mode == Mode::kSafe) {
    latchSafe(model, data, in, out);
    return;
  }

  const model::OperationalModel object = model::objectModel(model.object, obj, model.g_W);
  if (data.mode == Mode::kStabilising) {
    out.desired = sample(setpoint.trajectory, 0.0);
    bool all_still = true;
    for (int i = 0; i < N; ++i) {
      const model::RobotModel& robot = model.arms[i];
      model::RobotData& arm = data.arms[i];
      ArmVector& tau = out.torques[i];
      model::jacobian(robot, arm, robot.endEffectorBody(), obj.p_WC, data.J_G);
      model::multiplyMass(robot, arm, arm.qd, tau);
      tau = data.J_G.transpose() * (object.p / N) - model.gains.stabilise_damping * tau + arm.g;
      addGripperForce(model.gains, robot, tau);
      if (robot.gripperDof() >= 0 && std::abs(arm.qd[robot.gripperDof()]) >= model.gains.stabilise_speed)
        all_still = false;
    }
    data.still_cycles = (all_still && in_finite) ? data.still_cycles + 1 : 0;
    if (data.still_cycles > model.gains.stabilise_cycles) {
      // This cycle's torques are stabilising ones; the next cycle is the first cooperative one and starts the
      // trajectory clock.
      data.mode = Mode::kCooperative;
      data.twist_filtered << obj.v_WC, obj.w_WO;
      data.last_t = in.t;
      data.cooperative_start = std::numeric_limits<double>::quiet_NaN();
    }
    return;
  }

  // Cooperative: object motion through the augmented object, internal forces through the grasp matrix.
  if (std::isnan(data.cooperative_start)) data.cooperative_start = in.t;
  out.desired = sample(setpoint.trajectory, in.t - data.cooperative_start);
  const DesiredState& d = out.desired;
  data.augmented = object;
  for (int i = 0; i < N; ++i) {
    if (!model::armShare(model.arms[i], data.arms[i], obj.p_WC, data.shares[i])) out.model_ok = false;
    model::accumulate(data.augmented, data.shares[i].model);
  }
  // The measured twist, low-pass filtered: a friction-held object rocks in its pads at high frequency, and
  // Lambda_plus (mostly the arms' inertia) times K_v would feed that rocking back as grasp forces.
  Vector6 twist;
  twist << obj.v_WC, obj.w_WO;
  if (!in_finite) twist.setZero();
  const double dt = data.last_t < 0.0 ? 0.0 : std::max(in.t - data.last_t, 0.0);
  const double alpha = model.gains.velocity_filter > 0.0 ? dt / (model.gains.velocity_filter + dt) : 1.0;
  data.twist_filtered += alpha * (twist - data.twist_filtered);
  data.last_t = in.t;
  const Eigen::Vector3d v_WC = data.twist_filtered.template head<3>();
  const Eigen::Vector3d w_WO = data.twist_filtered.template tail<3>();
  const double kp = model.gains.kp, kv = model.gains.kv;
  Vector6 F_star;
  F_star.head<3>() = d.a + kv * (d.v - v_WC) + kp * (d.p - obj.p_WC);
  F_star.tail<3>() = d.alpha + kv * (d.w - w_WO) + kp * orientationError(d.q_WO, obj.q_WO);
  // F_plus = Lambda_plus F* + mu_plus + p_L (each arm's gravity is compensated in joint space below). It is
  // split by who has to produce it: each arm its own share Lambda_i F* + mu_i, at the object COM; the grasps
  // the object's share Lambda_L F* + mu_L + p_L, through G^-1. Sending all of F_plus through G^-1 (the course's
  // form) splits the arms' inertia evenly between the grasps: with unequal arms the difference is squeezed
  // through the object as an internal force error.
  out.F_plus.noalias() = data.augmented.Lambda * F_star;
  out.F_plus += data.augmented.mu + object.p;
  Vector6 F_object;
  F_object.noalias() = object.Lambda * F_star;
  F_object += object.mu + object.p;

  try {
    data.grasp.update(out.p_WG, obj.p_WC, out.z_WG);
    const typename grasp::GraspTypes<N>::Tensions t =
        grasp::GraspTypes<N>::Tensions::Constant(data.grasp.memberCount(), setpoint.internal_tension);
    data.grasp.solve(F_object, t, setpoint.internal_moments, out.f_cmd, out.m_cmd);
  } catch (const grasp::GraspError&) {
    out.model_ok = false;
  }
  if (!out.model_ok) {
    for (ArmVector& tau : out.torques) tau.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  for (int i = 0; i < N; ++i) {
    const model::RobotModel& robot = model.arms[i];
    model::RobotData& arm = data.arms[i];
    model::jacobian(robot, arm, robot.endEffectorBody(), out.p_WG.col(i), data.J_G);
    Vector6 F_i;
    F_i << out.f_cmd.template segment<3>(3 * i), out.m_cmd.template segment<3>(3 * i);
    ArmVector& tau = out.torques[i];
    tau.noalias() = data.J_G.transpose() * F_i;
    Vector6 F_arm;  // the arm's own share, at the object COM
    F_arm.noalias() = data.shares[i].model.Lambda * F_star;
    F_arm += data.shares[i].model.mu;
    tau.noalias() += data.shares[i].J_WC.transpose() * F_arm;
    tau += arm.g;
    addGripperForce(model.gains, robot, tau);
  }
}

template <int N>
void latchSafe(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
               ControlOutput<N>& out) {
  data.mode = Mode::kSafe;
  out.mode = Mode::kSafe;
  for (int i = 0; i < N; ++i) {
    const model::RobotModel& robot = model.arms[i];
    model::RobotData& arm = data.arms[i];
    const ArmState& s = finite(in.arms[i]) ? in.arms[i] : data.last_good[i];
    model::update(robot, arm, s.q, s.qd);
    safeTorques(model.gains, robot, arm, out.torques[i]);
    addGripperForce(model.gains, robot, out.torques[i]);
  }
}

template class ControllerData<2>;
template void step<2>(const ControllerModel<2>&, ControllerData<2>&, const Measurement<2>&, const Setpoint<2>&,
                      ControlOutput<2>&);
template void latchSafe<2>(const ControllerModel<2>&, ControllerData<2>&, const Measurement<2>&,
                           ControlOutput<2>&);

}  // namespace coopmanip::control
