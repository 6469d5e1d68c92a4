#include "coopmanip/control/cooperative_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "coopmanip/control/controller_stages.hpp"
#include "coopmanip/grasp/grasp_error.hpp"
#include "named.hpp"

namespace coopmanip::control {

using model::ArmVector;
using model::Vector6;

std::string_view modeName(Mode mode) {
  switch (mode) {
    case Mode::kStabilising:
      return "stabilising";
    case Mode::kCooperative:
      return "cooperative";
    case Mode::kSafe:
      return "safe";
    case Mode::kIndependent:
      return "independent";
  }
  return "?";
}

bool parseMode(std::string_view name, Mode& mode) { return detail::parseNamed(name, kModes, modeName, mode); }

std::string_view internalForceModeName(InternalForceMode mode) {
  return mode == InternalForceMode::kOptimal ? "optimal" : "fixed";
}

bool parseInternalForceMode(std::string_view name, InternalForceMode& mode) {
  if (name == "fixed")
    mode = InternalForceMode::kFixed;
  else if (name == "optimal")
    mode = InternalForceMode::kOptimal;
  else
    return false;
  return true;
}

namespace {

bool finite(const ArmState& s) { return s.q.allFinite() && s.qd.allFinite(); }

template <int N>
bool finite(const Measurement<N>& in, int n) {
  for (int i = 0; i < n; ++i)
    if (!finite(in.arms[i])) return false;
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
  // Each joint's limit: the arm's own where it is lower than the controller's.
  for (int j = 0; j < tau.size(); ++j) {
    const double limit = std::min(gains.torque_limit, robot.torqueLimits()[j]);
    tau[j] = std::clamp(tau[j], -limit, limit);
  }
}

// Every wrist reading finite.
template <int N>
bool wristsFinite(const Measurement<N>& in, int n) {
  for (int i = 0; i < n; ++i)
    if (!in.wrist[i].force.allFinite() || !in.wrist[i].torque.allFinite()) return false;
  return true;
}

// The PI on the sensed internal force error: the correction kp e + ki integral(e) of the chosen internal
// forces (out.tensions, out.moments), each entry within its bound; the integral stops where its own term
// reaches the bound (anti-windup).
template <int N>
void internalFeedback(const ControllerGains& gains, ControllerData<N>& data, ControlOutput<N>& out,
                      int members, double dt) {
  const int moments = static_cast<int>(out.moments.size());
  const int m = members + moments;
  if (data.feedback_integral.size() != m) data.feedback_integral.setZero(m);
  out.tension_correction.setZero(members);
  out.moment_correction.setZero(moments);
  for (int k = 0; k < m; ++k) {
    const bool tension = k < members;
    const double bound = tension ? gains.feedback_force_limit : gains.feedback_moment_limit;
    const double e = tension ? out.tensions[k] - out.tensions_sensed[k]
                             : out.moments[k - members] - out.moments_sensed[k - members];
    double& integral = data.feedback_integral[k];
    if (gains.feedback_ki > 0.0) {
      const double most = bound / gains.feedback_ki;
      integral = std::clamp(integral + e * dt, -most, most);
    }
    const double c = std::clamp(gains.feedback_kp * e + gains.feedback_ki * integral, -bound, bound);
    (tension ? out.tension_correction[k] : out.moment_correction[k - members]) = c;
  }
}

// The joint disturbance observer's update for arm i: the joint torques its model and its sensed grasp wrench
// w (world, about the grasp point p_WG) do not explain, A qddot + b - Gamma_last + J_G^T w on the arm joints,
// low-pass filtered at the observer's gain. J_WC is the arm's Jacobian at the object point p_WC.
template <int N>
void observeDisturbance(const ControllerGains& gains, const model::RobotModel& robot, ControllerData<N>& data,
                        int i, const model::ArmJacobian& J_WC, const Eigen::Vector3d& p_WC,
                        const Eigen::Vector3d& p_WG, const Vector6& w, double dt) {
  const model::RobotData& arm = data.arms[i];
  ArmVector& scratch = data.posture_scratch;
  ArmVector& residual = data.posture_tau;
  scratch = (arm.qd - data.sent_qd[i]) / dt;
  model::multiplyMass(robot, arm, scratch, residual);
  residual += arm.h - data.sent[i];
  Vector6 w_C = w;  // the same wrench about the object point
  w_C.tail<3>() += (p_WG - p_WC).cross(w.head<3>());
  residual.noalias() += J_WC.transpose() * w_C;
  if (!residual.allFinite()) return;
  const double alpha = 1.0 - std::exp(-gains.observer_gain * dt);
  const int na = robot.armDof();
  data.disturbance[i].head(na) += alpha * (residual.head(na) - data.disturbance[i].head(na));
}

}  // namespace

void addGripperForce(double grip, const model::RobotModel& robot, ArmVector& tau) {
  if (robot.gripperDof() < 0) return;
  for (int j = robot.armDof(); j < robot.dof(); ++j) {
    const double limit = robot.torqueLimits()[j];
    tau[j] = std::clamp(tau[j] + grip, -limit, limit);
  }
}

void postureTorques(const ControllerGains& gains, const model::RobotModel& robot, const model::RobotData& arm,
                    const model::ArmShare& share, const model::Cholesky6& LambdaInv,
                    const ArmVector& posture, ArmVector& scratch, ArmVector& tau) {
  const int n = robot.dof(), na = robot.armDof();
  // The posture acceleration: PD to the target, and a push back from any limit the joint is within the zone
  // of.
  scratch.setZero(n);
  for (int j = 0; j < na; ++j) {
    double a = gains.posture_kp * (posture[j] - arm.q[j]) - gains.posture_kv * arm.qd[j];
    const double lo = robot.lowerLimits()[j], hi = robot.upperLimits()[j];
    if (arm.q[j] < lo + gains.limit_zone) a += gains.limit_kp * (lo + gains.limit_zone - arm.q[j]);
    if (arm.q[j] > hi - gains.limit_zone) a -= gains.limit_kp * (arm.q[j] - (hi - gains.limit_zone));
    scratch[j] = a;
  }
  model::multiplyMass(robot, arm, scratch, tau);
  for (int j = na; j < n; ++j) tau[j] = 0.0;  // the fingers keep their grip
  // N^T tau0 = tau0 - J^T Lambda (J A^-1 tau0): no acceleration of the grasp, so no wrench on the object.
  model::solveFactor(robot, arm, tau, scratch);  // J A^-1 tau0 = (J L^-T) (L^-1 tau0)
  const model::Vector6 task = LambdaInv.solve(share.JLinvT * scratch);
  tau.noalias() -= share.J_WC.transpose() * task;
}

namespace {

// The arm count, checked before anything is sized by it.
template <int N>
int checkedArmCount(const ControllerModel<N>& model) {
  const int n = static_cast<int>(model.arms.size());
  if (N == kAnyArms ? (n < 2 || n > kMaxArms) : n != N)
    throw model::ModelError("the controller is built for " +
                            (N == kAnyArms ? "2 to " + std::to_string(kMaxArms) : std::to_string(N)) +
                            " arms, the model has " + std::to_string(n));
  return n;
}

}  // namespace

template <int N>
ControllerData<N>::ControllerData(const ControllerModel<N>& model)
    : grasp(initialLayout<N>(checkedArmCount(model), model.members)) {
  const int n = static_cast<int>(model.arms.size());
  // Every slot, used or not: an Eigen decomposition before compute() holds an indeterminate status, and
  // copying it (the loop's reset copies its data) would read it (UBSan: an invalid ComputationInfo).
  for (auto& share : shares) share.LambdaInv.compute(model::Matrix6::Identity());
  arms.reserve(n);
  for (int i = 0; i < n; ++i) {
    arms.emplace_back(model.arms[i]);
    contacts[i] = graspContact(model.arms[i]);
    grip[i] = gripperForce(model, i);
    const int n = model.arms[i].dof();
    last_good[i].q.setZero(n);
    last_good[i].qd.setZero(n);
    disturbance[i].setZero(n);
    sent[i].setZero(n);
    sent_qd[i].setZero(n);
    const int na = model.arms[i].armDof();
    if (i < static_cast<int>(model.postures.size()) && model.postures[i].size() != 0) {
      if (model.postures[i].size() != na)
        throw model::ModelError(armName(model, i) + ": a posture of " +
                                std::to_string(model.postures[i].size()) + " joint positions for " +
                                std::to_string(na) + " arm joints");
      posture[i] = model.postures[i];
    }
  }
}

template <int N>
void graspFrames(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
                 ControlOutput<N>& out) {
  for (std::size_t i = 0; i < model.arms.size(); ++i) {
    const model::RobotModel& robot = model.arms[i];
    model::update(robot, data.arms[i], in.arms[i].q, in.arms[i].qd);
    const Eigen::Isometry3d X_WG = model::graspPose(robot, data.arms[i]);
    out.p_WG.col(i) = X_WG.translation();
    out.z_WG.col(i) = X_WG.linear().col(2);
    data.closing_W[i] = model::linkPose(robot, data.arms[i], robot.endEffectorBody()).linear() * data.contacts[i].n_E;
  }
}

template <int N>
void stabilise(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
               const model::OperationalModel& object, const Setpoint<N>& setpoint, ControlOutput<N>& out) {
  const int n = static_cast<int>(model.arms.size());
  const model::ObjectState& obj = in.object;
  out.desired = sample(setpoint.trajectory, 0.0);
  bool all_still = true;
  for (int i = 0; i < n; ++i) {
    const model::RobotModel& robot = model.arms[i];
    model::RobotData& arm = data.arms[i];
    ArmVector& tau = out.torques[i];
    model::jacobian(robot, arm, robot.endEffectorBody(), obj.p_WC, data.J_G);
    model::multiplyMass(robot, arm, arm.qd, tau);
    tau = data.J_G.transpose() * (object.p / n) - model.gains.stabilise_damping * tau + arm.g;
    out.grip[i] = data.grip[i] = gripperForce(model, i);
    addGripperForce(out.grip[i], robot, tau);
    // Settled: the gripper still (it has closed on the object), or for an arm without one its hand.
    const double speed = robot.gripperDof() >= 0 ? std::abs(arm.qd[robot.gripperDof()])
                                                 : (data.J_G.template topRows<3>() * arm.qd).norm();
    if (speed >= settleSpeed(model, i)) all_still = false;
  }
  data.still_cycles = (all_still && finite(in, n)) ? data.still_cycles + 1 : 0;
  if (data.still_cycles > model.gains.stabilise_cycles) {
    // This cycle's torques are stabilising ones; the next cycle is the first cooperative one and starts the
    // trajectory clock.
    data.mode = Mode::kCooperative;
    data.twist_filtered << obj.v_WC, obj.w_WO;
    data.last_t = in.t;
    data.cooperative_start = std::numeric_limits<double>::quiet_NaN();
  }
}

template <int N>
bool armTerms(const ControllerModel<N>& model, ControllerData<N>& data, const Eigen::Vector3d& p_WC) {
  bool ok = true;
  for (std::size_t i = 0; i < model.arms.size(); ++i)
    ok = model::armTerms(model.arms[i], data.arms[i], p_WC, data.shares[i], data.bias_z) && ok;
  return ok;
}

template <int N>
model::Vector6 commandedAcceleration(const ControllerModel<N>& model, ControllerData<N>& data,
                                     const Measurement<N>& in, bool in_finite, const DesiredState& d,
                                     CycleTime& time) {
  const model::ObjectState& obj = in.object;
  // The measured twist, low-pass filtered: a friction-held object rocks in its pads at high frequency, and
  // Lambda_plus (mostly the arms' inertia) times K_v would feed that rocking back as grasp forces.
  Vector6 twist;
  twist << obj.v_WC, obj.w_WO;
  if (!in_finite) twist.setZero();
  time.dt = data.last_t < 0.0 ? 0.0 : std::max(in.t - data.last_t, 0.0);
  const double alpha = model.gains.velocity_filter > 0.0 ? time.dt / (model.gains.velocity_filter + time.dt) : 1.0;
  data.twist_filtered += alpha * (twist - data.twist_filtered);
  data.last_t = in.t;
  time.dt_integrate = time.dt > 2.0 * model.gains.period ? model.gains.period : time.dt;
  const Eigen::Vector3d v_WC = data.twist_filtered.template head<3>();
  const Eigen::Vector3d w_WO = data.twist_filtered.template tail<3>();
  const double kp = model.gains.kp, kv = model.gains.kv;
  Vector6 F_star;
  F_star.head<3>() = d.a + kv * (d.v - v_WC) + kp * (d.p - obj.p_WC);
  F_star.tail<3>() = d.alpha + kv * (d.w - w_WO) + kp * orientationError(d.q_WO, obj.q_WO);
  // The pose integral takes up what the model lacks of the object's weight once the arms carry it; while a
  // pick and place's load moves onto them the support holds the object up, and an integral would press it in.
  const bool resting = model.task.type == TaskType::kPickAndPlace && data.task.phase == TaskPhase::kLoad;
  if (model.gains.ki > 0.0 && in_finite && !resting) {
    Vector6 e;
    e << d.p - obj.p_WC, orientationError(d.q_WO, obj.q_WO);
    const double most = model.gains.integral_limit / model.gains.ki;
    data.pose_integral = (data.pose_integral + e * time.dt_integrate).cwiseMax(-most).cwiseMin(most);
    F_star += model.gains.ki * data.pose_integral;
  }
  return F_star;
}

// F_plus = Lambda_plus F* + mu_plus + p_L (each arm's gravity is compensated in joint space). It is split by
// who has to produce it: each arm its own share Lambda_i F* + mu_i, at the object COM; the grasps the object's
// share Lambda_L F* + mu_L + p_L, through G^-1. Sending all of F_plus through G^-1 (the course's form) splits
// the arms' inertia evenly between the grasps: with unequal arms the difference is squeezed through the
// object as an internal force error.
template <int N>
model::Vector6 objectForce(ControllerData<N>& data, const model::OperationalModel& object,
                           const model::Vector6& F_star, int arms, ControlOutput<N>& out) {
  Vector6 F_object;
  F_object.noalias() = object.Lambda * F_star;
  F_object += object.mu + object.p;
  out.F_plus = F_object;
  for (int i = 0; i < arms; ++i) {
    data.F_arm[i] = data.shares[i].LambdaInv.solve(F_star + data.shares[i].bias);
    out.F_plus += data.F_arm[i];
  }
  return F_object;
}

template <int N>
void chooseInternalForces(const ControllerModel<N>& model, ControllerData<N>& data, const Setpoint<N>& setpoint,
                          const model::Vector6& F_object, ControlOutput<N>& out) {
  const int n = static_cast<int>(model.arms.size());
  const int members = data.grasp.memberCount();
  out.internal_feasible = true;
  if (model.gains.internal_forces == InternalForceMode::kOptimal) {
    internalForceProblem(data.grasp, F_object, data.contacts.data(), data.closing_W.data(), data.internal_problem,
                         out.f_cmd, out.m_cmd);
    solveInternalForces(model.gains.optimiser, data.internal_problem, data.internal_solution);
    const InternalVector& y = data.internal_solution.y;
    out.tensions = y.head(members);
    out.moments = y.segment(members, data.grasp.internalMomentCount());
    out.internal_feasible = data.internal_solution.feasible;
    for (int i = 0; i < n; ++i) out.grip[i] = data.internal_solution.grip[i];
  } else {
    out.tensions = memberTensions(setpoint, members);
    if (out.tensions.size() != members) throw grasp::GraspError("a tension setpoint of the wrong size");
    out.moments = setpoint.internal_moments;
    for (int i = 0; i < n; ++i) out.grip[i] = gripperForce(model, i);
  }
}

template <int N>
void senseGrasps(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
                 bool in_finite, const model::Vector6& F_star, double dt, ControlOutput<N>& out) {
  const int n = static_cast<int>(model.arms.size());
  const model::ObjectState& obj = in.object;
  out.sensed = in.wrist_sensed && in_finite && wristsFinite(in, n);
  for (int i = 0; i < n && out.sensed; ++i) out.sensed = model.arms[i].wristSite() >= 0;
  if (!out.sensed) return;
  // Each hand's grasp wrench, the hand moving with the object at the commanded acceleration.
  const HandMotion motion{obj.p_WC, F_star, data.twist_filtered.template tail<3>()};
  out.f_sensed.resize(3 * n);
  out.m_sensed.resize(3 * n);
  for (int i = 0; i < n; ++i) {
    const Vector6 w =
        sensedGraspWrench(model.arms[i], data.arms[i], in.wrist[i], model.g_W, motion, out.p_WG.col(i));
    out.f_sensed.template segment<3>(3 * i) = w.head<3>();
    out.m_sensed.template segment<3>(3 * i) = w.tail<3>();
    // The slip reflex: a sensed wrench that needs more grip than the grasp has (its friction, or its tilting
    // moment, past the margin) gets the grip that brings it back within.
    if (model.gains.internal_feedback && model.gains.slip_reflex && data.contacts[i].has_pads)
      out.grip[i] = std::max(out.grip[i], neededGrip(model.gains.optimiser, data.contacts[i], data.closing_W[i], w));
    if (model.gains.disturbance_observer && dt > 0.0)
      observeDisturbance(model.gains, model.arms[i], data, i, data.shares[i].J_WC, obj.p_WC, out.p_WG.col(i), w,
                         dt);
  }
  out.tensions_sensed = data.grasp.tensions(out.f_sensed);
  out.moments_sensed = data.grasp.internalMoments(out.m_sensed);
}

template <int N>
void commandGraspWrenches(const ControllerModel<N>& model, ControllerData<N>& data,
                          const model::Vector6& F_object, double dt_integrate, ControlOutput<N>& out) {
  const ControllerGains& gains = model.gains;
  // A grip rises at once and falls at the release rate: the grasp never holds less than it needs.
  if (gains.internal_forces == InternalForceMode::kOptimal || gains.internal_feedback) {
    const double fall = gains.grip_release_rate * dt_integrate;
    for (std::size_t i = 0; i < model.arms.size(); ++i) {
      out.grip[i] = std::max(out.grip[i], data.grip[i] - fall);
      if (gains.internal_feedback) out.grip[i] = std::min(out.grip[i], data.contacts[i].grip_max);
    }
  }
  const int members = data.grasp.memberCount();
  if (gains.internal_feedback && out.sensed) {
    internalFeedback(gains, data, out, members, dt_integrate);
  } else {
    out.tension_correction.setZero(members);
    out.moment_correction.setZero(out.moments.size());
  }
  if (gains.load_distribution == LoadDistribution::kVirtualLinkage) {
    data.grasp.solve(F_object, out.tensions + out.tension_correction, out.moments + out.moment_correction,
                     out.f_cmd, out.m_cmd);
    return;
  }
  // The minimum-norm G^+ F_L, the internal forces asked on top: what G^+ squeezes besides is the table's point.
  typename grasp::GraspTypes<N>::Stacked f, m;
  data.grasp.solve(Vector6::Zero(), out.tensions + out.tension_correction, out.moments + out.moment_correction, f, m);
  minimumNormWrenches(data.grasp, F_object, out.f_cmd, out.m_cmd);
  out.f_cmd += f;
  out.m_cmd += m;
}

// Gamma_i = J_Gi^T [f_i; m_i] + J_i^T F_arm_i + g_i, with the grasp wrench moved to the COM point so one
// Jacobian serves both: J_G^T [f; m] = J_C^T [f; m + (p_G - p_C) x f].
template <int N>
void assembleTorques(const ControllerModel<N>& model, ControllerData<N>& data, const Eigen::Vector3d& p_WC,
                     ControlOutput<N>& out) {
  for (std::size_t i = 0; i < model.arms.size(); ++i) {
    const model::RobotModel& robot = model.arms[i];
    const model::RobotData& arm = data.arms[i];
    const Eigen::Vector3d f = out.f_cmd.template segment<3>(3 * i);
    const Eigen::Vector3d m = out.m_cmd.template segment<3>(3 * i);
    Vector6 F_i = data.F_arm[i];
    F_i.head<3>() += f;
    F_i.tail<3>() += m + (out.p_WG.col(i) - p_WC).cross(f);
    ArmVector& tau = out.torques[i];
    tau.noalias() = data.shares[i].J_WC.transpose() * F_i;
    tau += arm.g;
    if (robot.armDof() > 6) {  // self-motion: held by the posture task, out of the object's way
      postureTorques(model.gains, robot, arm, data.shares[i], data.shares[i].LambdaInv, data.posture[i],
                     data.posture_scratch, data.posture_tau);
      tau += data.posture_tau;
    }
    if (model.gains.disturbance_observer) {
      const double most = model.gains.observer_limit;
      out.disturbance[i] = data.disturbance[i].cwiseMax(-most).cwiseMin(most);
      tau -= out.disturbance[i];
    }
    data.grip[i] = out.grip[i];
    addGripperForce(out.grip[i], robot, tau);
  }
}

namespace {

// The cooperative phase's desired state: the trajectory from the phase's first cycle, entered through the
// start ramp (a hold where the object is, blended into the trajectory) when there is one.
template <int N>
void desiredState(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
                  const Setpoint<N>& setpoint, ControlOutput<N>& out) {
  if (std::isnan(data.cooperative_start)) {
    data.cooperative_start = in.t;
    if (model.gains.start_ramp > 0.0) {
      TrajectoryConfig hold = setpoint.trajectory;  // where the object is now, at rest
      hold.type = TrajectoryType::kHold;
      hold.center = in.object.p_WC;
      hold.orientation = in.object.q_WO;
      data.blend.duration = model.gains.start_ramp;
      data.blend.since = in.t;
      data.blend.leave(hold, in.t, in.t);
    }
  }
  out.desired = sample(setpoint.trajectory, in.t - data.cooperative_start);
  out.desired = data.blend.apply(out.desired, in.t);
}

// The cooperative phase under a scheme other than the augmented object's (schemes.cpp): its grasp wrenches,
// the wrist sensors read as for the augmented object (with the path's acceleration for the hands' own motion), the sensed internal force PI where the scheme has internal forces
// (the object impedance's springs), then the torques.
template <int N>
void otherScheme(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
                 bool in_finite, const Setpoint<N>& setpoint, ControlOutput<N>& out) {
  const int n = static_cast<int>(model.arms.size());
  desiredState(model, data, in, setpoint, out);
  CycleTime time;
  commandedAcceleration(model, data, in, in_finite, out.desired, time);  // the clock and the filtered twist
  // The hands' acceleration the wrist sensing takes out: the path's (these schemes command no object's).
  Vector6 a_d;
  a_d << out.desired.a, out.desired.alpha;
  try {
    data.grasp.update(out.p_WG, in.object.p_WC, out.z_WG);
    schemeWrenches(model, data, in, setpoint, time.dt_integrate, out);
    if (out.model_ok) senseGrasps(model, data, in, in_finite, a_d, time.dt, out);
    const int members = data.grasp.memberCount();
    out.tension_correction.setZero(members);
    out.moment_correction.setZero(out.moments.size());
    if (out.model_ok && out.sensed && model.gains.internal_feedback && model.gains.scheme == Scheme::kObjectImpedance) {
      internalFeedback(model.gains, data, out, members, time.dt_integrate);
      typename grasp::GraspTypes<N>::Stacked f, m;
      data.grasp.solve(Vector6::Zero(), out.tension_correction, out.moment_correction, f, m);
      out.f_cmd += f;
      out.m_cmd += m;
    }
  } catch (const grasp::GraspError&) {
    out.model_ok = false;
  }
  if (!out.model_ok) {
    for (int i = 0; i < n; ++i) out.torques[i].setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  schemeTorques(model, data, out);
}

template <int N>
void stepMode(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
              const Setpoint<N>& setpoint, ControlOutput<N>& out) {
  const int n = static_cast<int>(model.arms.size());
  const bool in_finite = finite(in, n);
  out.mode = data.mode;
  out.model_ok = true;
  out.p_WG.resize(3, n);  // bounded sizes: nothing allocated
  out.z_WG.resize(3, n);
  for (int i = 0; i < n; ++i) {
    if (!finite(in.arms[i])) continue;
    data.last_good[i] = in.arms[i];
    if (data.posture[i].size() == 0) data.posture[i] = in.arms[i].q.head(model.arms[i].armDof());
  }
  if (data.mode == Mode::kSafe) {  // latchSafe updates the arm models itself (from the last finite state)
    latchSafe(model, data, in, out);
    for (int i = 0; i < n; ++i) {
      const Eigen::Isometry3d X_WG = model::graspPose(model.arms[i], data.arms[i]);
      out.p_WG.col(i) = X_WG.translation();
      out.z_WG.col(i) = X_WG.linear().col(2);
    }
    return;
  }
  const bool task = model.task.type == TaskType::kPickAndPlace;
  if (task && std::isnan(data.task.since) && in_finite) startTask(model, data, in);
  graspFrames(model, data, in, out);
  model::OperationalModel object = model::objectModel(model.object, in.object, model.g_W);
  if (data.mode == Mode::kStabilising) return stabilise(model, data, in, object, setpoint, out);
  if (data.mode == Mode::kIndependent) {
    independentArms(model, data, in, out);
    out.mode = data.mode;
    out.desired = atRest(in.object.p_WC, in.object.q_WO);
    out.sensed = false;
    return advanceTask(model, data, in, out);
  }

  if (model.gains.scheme != Scheme::kAugmentedObject) return otherScheme(model, data, in, in_finite, setpoint, out);

  // Cooperative: object motion through the augmented object, internal forces through the grasp matrix. In a
  // pick and place the object's weight is the arms' only in part while a support carries the rest
  // (docs/theory.md, "Load transfer"), and unload ramps the internal forces and the grip down.
  if (task) {
    out.desired = taskDesired(model, data, in);
    object.p *= data.task.load_share;
  } else {
    desiredState(model, data, in, setpoint, out);
  }
  if (!armTerms(model, data, in.object.p_WC)) out.model_ok = false;
  CycleTime time;
  const Vector6 F_star = commandedAcceleration(model, data, in, in_finite, out.desired, time);
  const Vector6 F_object = objectForce(data, object, F_star, n, out);
  try {
    data.grasp.update(out.p_WG, in.object.p_WC, out.z_WG);
    chooseInternalForces(model, data, setpoint, F_object, out);
    if (task && data.task.force_scale < 1.0) {
      out.tensions *= data.task.force_scale;
      out.moments *= data.task.force_scale;
      for (int i = 0; i < n; ++i) out.grip[i] *= data.task.force_scale;
    }
    senseGrasps(model, data, in, in_finite, F_star, time.dt, out);
    commandGraspWrenches(model, data, F_object, time.dt_integrate, out);
  } catch (const grasp::GraspError&) {
    out.model_ok = false;
  }
  if (!out.model_ok) {
    for (int i = 0; i < n; ++i) out.torques[i].setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  assembleTorques(model, data, in.object.p_WC, out);
  if (task) advanceTask(model, data, in, out);
}

}  // namespace

template <int N>
void step(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
          const Setpoint<N>& setpoint, ControlOutput<N>& out) {
  const int n = static_cast<int>(model.arms.size());
  for (int i = 0; i < n; ++i) out.disturbance[i].setZero(model.arms[i].dof());
  stepMode(model, data, in, setpoint, out);
  // What the disturbance observer compares the next measurement with.
  for (int i = 0; i < n; ++i) {
    if (!out.torques[i].allFinite() || !finite(in.arms[i])) continue;
    data.sent[i] = out.torques[i];
    data.sent_qd[i] = in.arms[i].qd;
  }
}

template <int N>
void latchSafe(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
               ControlOutput<N>& out) {
  data.mode = Mode::kSafe;
  out.mode = Mode::kSafe;
  for (int i = 0; i < static_cast<int>(model.arms.size()); ++i) {
    const model::RobotModel& robot = model.arms[i];
    model::RobotData& arm = data.arms[i];
    const ArmState& s = finite(in.arms[i]) ? in.arms[i] : data.last_good[i];
    model::update(robot, arm, s.q, s.qd);
    safeTorques(model.gains, robot, arm, out.torques[i]);
    // The safe controller holds on: the larger of the constant grip and the last commanded one.
    out.grip[i] = std::max(gripperForce(model, static_cast<int>(i)), data.grip[i]);
    addGripperForce(out.grip[i], robot, out.torques[i]);
  }
}

template <int N>
void changeTrajectory(ControllerData<N>& data, Setpoint<N>& setpoint, const TrajectoryConfig& next, double t,
                      double blend_time) {
  const bool running = data.mode == Mode::kCooperative && !std::isnan(data.cooperative_start);
  if (running && blend_time > 0.0) {
    data.blend.duration = blend_time;
    data.blend.leave(setpoint.trajectory, data.cooperative_start, t);
    if (next.type != setpoint.trajectory.type) data.cooperative_start = t;
  }
  setpoint.trajectory = next;
}

template class ControllerData<2>;
template void changeTrajectory<2>(ControllerData<2>&, Setpoint<2>&, const TrajectoryConfig&, double, double);
template void step<2>(const ControllerModel<2>&, ControllerData<2>&, const Measurement<2>&,
                      const Setpoint<2>&, ControlOutput<2>&);
template void latchSafe<2>(const ControllerModel<2>&, ControllerData<2>&, const Measurement<2>&,
                           ControlOutput<2>&);

template class ControllerData<kAnyArms>;
template void changeTrajectory<kAnyArms>(ControllerData<kAnyArms>&, Setpoint<kAnyArms>&,
                                         const TrajectoryConfig&, double, double);
template void step<kAnyArms>(const ControllerModel<kAnyArms>&, ControllerData<kAnyArms>&,
                             const Measurement<kAnyArms>&, const Setpoint<kAnyArms>&,
                             ControlOutput<kAnyArms>&);
template void latchSafe<kAnyArms>(const ControllerModel<kAnyArms>&, ControllerData<kAnyArms>&,
                                  const Measurement<kAnyArms>&, ControlOutput<kAnyArms>&);

#define COOPMANIP_CONTROLLER_STAGES(N)                                                                          \
  template void graspFrames<N>(const ControllerModel<N>&, ControllerData<N>&, const Measurement<N>&,            \
                               ControlOutput<N>&);                                                               \
  template void stabilise<N>(const ControllerModel<N>&, ControllerData<N>&, const Measurement<N>&,              \
                             const model::OperationalModel&, const Setpoint<N>&, ControlOutput<N>&);            \
  template bool armTerms<N>(const ControllerModel<N>&, ControllerData<N>&, const Eigen::Vector3d&);             \
  template model::Vector6 commandedAcceleration<N>(const ControllerModel<N>&, ControllerData<N>&,               \
                                                   const Measurement<N>&, bool, const DesiredState&, CycleTime&); \
  template model::Vector6 objectForce<N>(ControllerData<N>&, const model::OperationalModel&,                    \
                                         const model::Vector6&, int, ControlOutput<N>&);                        \
  template void chooseInternalForces<N>(const ControllerModel<N>&, ControllerData<N>&, const Setpoint<N>&,      \
                                        const model::Vector6&, ControlOutput<N>&);                              \
  template void senseGrasps<N>(const ControllerModel<N>&, ControllerData<N>&, const Measurement<N>&, bool,      \
                               const model::Vector6&, double, ControlOutput<N>&);                               \
  template void commandGraspWrenches<N>(const ControllerModel<N>&, ControllerData<N>&, const model::Vector6&,   \
                                        double, ControlOutput<N>&);                                             \
  template void assembleTorques<N>(const ControllerModel<N>&, ControllerData<N>&, const Eigen::Vector3d&,       \
                                   ControlOutput<N>&);
COOPMANIP_CONTROLLER_STAGES(2)
COOPMANIP_CONTROLLER_STAGES(kAnyArms)
#undef COOPMANIP_CONTROLLER_STAGES

}  // namespace coopmanip::control
