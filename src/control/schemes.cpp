// The cooperative phase's schemes other than the augmented object's (scheme.hpp; docs/theory.md, "Control
// schemes"), and the minimum-norm load distribution. What each measures: the decentralized arms and the
// leader their own encoders; a follower its own and the leader's encoders; the object impedance every arm's
// encoders (its object pose is estimated from the grasp frames). None reads the object's measured pose to
// control it; the wrist sensors are read as for the augmented object (what the run reports, the sensed loop).

#include <cmath>
#include <limits>

#include "coopmanip/control/controller_stages.hpp"
#include "coopmanip/control/pose_path.hpp"
#include "coopmanip/grasp/grasp_error.hpp"
#include "coopmanip/math/skew.hpp"
#include "named.hpp"

namespace coopmanip::control {

using model::ArmVector;
using model::Vector6;

std::string_view schemeName(Scheme scheme) {
  switch (scheme) {
    case Scheme::kAugmentedObject:
      return "augmented_object";
    case Scheme::kDecentralized:
      return "decentralized";
    case Scheme::kLeaderFollower:
      return "leader_follower";
    case Scheme::kObjectImpedance:
      return "object_impedance";
  }
  return "?";
}

bool parseScheme(std::string_view name, Scheme& scheme) { return detail::parseNamed(name, kSchemes, schemeName, scheme); }

std::string_view loadDistributionName(LoadDistribution distribution) {
  return distribution == LoadDistribution::kPseudoInverse ? "pseudo_inverse" : "virtual_linkage";
}

bool parseLoadDistribution(std::string_view name, LoadDistribution& distribution) {
  return detail::parseNamed(name, kLoadDistributions, loadDistributionName, distribution);
}

template <int N>
void minimumNormWrenches(const grasp::GraspMatrix<N>& grasp, const Vector6& W,
                         typename grasp::GraspTypes<N>::Stacked& f, typename grasp::GraspTypes<N>::Stacked& m) {
  // G_i = [I 0; [r_i]x I] maps grasp i's [f_i; m_i] to the object wrench about O; G^+ W = G^T (G G^T)^-1 W,
  // with G G^T = sum_i [I, -[r_i]x; [r_i]x, I - [r_i]x^2] and G_i^T y = [y_f - r_i x y_m; y_m].
  const int n = grasp.graspCount();
  model::Matrix6 GGt = model::Matrix6::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix3d R = skew(Eigen::Vector3d(grasp.points().col(i) - grasp.reference()));
    GGt.topLeftCorner<3, 3>() += Eigen::Matrix3d::Identity();
    GGt.topRightCorner<3, 3>() -= R;
    GGt.bottomLeftCorner<3, 3>() += R;
    GGt.bottomRightCorner<3, 3>() += Eigen::Matrix3d::Identity() - R * R;
  }
  const Vector6 y = GGt.llt().solve(W);
  f.resize(3 * n);
  m.resize(3 * n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d r = grasp.points().col(i) - grasp.reference();
    f.template segment<3>(3 * i) = y.head<3>() - r.cross(y.tail<3>());
    m.template segment<3>(3 * i) = y.tail<3>();
  }
}

namespace {

using detail::pose;

// The orientation error taking frame `from` to `to`, world axes (rad): the rotation's log (pose_path.hpp).
Eigen::Vector3d rotationError(const Eigen::Matrix3d& to, const Eigen::Matrix3d& from) {
  return logRotation(Eigen::Quaterniond(to * from.transpose()));
}

// The desired state of a point rigidly carried at r (world, from the COM) by the object's desired motion.
DesiredState carried(const DesiredState& d, const Eigen::Isometry3d& X_CG) {
  DesiredState g = d;
  const Eigen::Isometry3d X_WG = pose(d.p, d.q_WO) * X_CG;
  const Eigen::Vector3d r = X_WG.translation() - d.p;
  g.p = X_WG.translation();
  g.q_WO = Eigen::Quaterniond(X_WG.linear());
  g.v = d.v + d.w.cross(r);
  g.a = d.a + d.alpha.cross(r) + d.w.cross(d.w.cross(r));
  return g;
}

// Arm i's operational-space torques toward the grasp-frame state g: J^T (Lambda (F*) + mu) + g_i, with
// F* = a_g + kv (v_g - v) + kp e and the weight share F_share fed forward at the grasp point.
template <int N>
void trackGrasp(const ControllerModel<N>& model, ControllerData<N>& data, int i, const DesiredState& g,
                const Vector6& F_share, double dt, ControlOutput<N>& out) {
  const model::RobotModel& robot = model.arms[i];
  model::RobotData& arm = data.arms[i];
  const model::ArmShare& share = data.shares[i];
  const Eigen::Isometry3d X_WG = model::graspPose(robot, arm);
  const Vector6 twist = share.J_WC * arm.qd;
  Vector6 e;
  e << g.p - X_WG.translation(), rotationError(g.q_WO.toRotationMatrix(), X_WG.linear());
  Vector6 F_star;
  F_star.head<3>() = g.a + model.gains.kv * (g.v - twist.head<3>()) + model.gains.kp * e.head<3>();
  F_star.tail<3>() = g.alpha + model.gains.kv * (g.w - twist.tail<3>()) + model.gains.kp * e.tail<3>();
  if (model.gains.ki > 0.0) {  // the pose loop's integral, as the augmented object's, on the arm's own pose
    const double most = model.gains.integral_limit / model.gains.ki;
    data.arm_integral[i] = (data.arm_integral[i] + e * dt).cwiseMax(-most).cwiseMin(most);
    F_star += model.gains.ki * data.arm_integral[i];
  }
  ArmVector& tau = out.torques[i];
  tau.noalias() = share.J_WC.transpose() * (share.LambdaInv.solve(F_star + share.bias) + F_share);
}

// A follower's Cartesian impedance toward its held pose relative to the leader's measured grasp frame.
template <int N>
void followLeader(const ControllerModel<N>& model, ControllerData<N>& data, int i, const Vector6& F_share,
                  ControlOutput<N>& out) {
  const Impedance& k = model.gains.follower;
  const model::RobotModel& leader = model.arms[0];
  const Eigen::Isometry3d X_WL = model::graspPose(leader, data.arms[0]);
  const Vector6 leader_twist = data.shares[0].J_WC * data.arms[0].qd;
  const Eigen::Isometry3d target = X_WL * data.X_LG_held[i];
  const Eigen::Isometry3d X_WG = model::graspPose(model.arms[i], data.arms[i]);
  const Vector6 twist = data.shares[i].J_WC * data.arms[i].qd;
  const Eigen::Vector3d v_target =
      leader_twist.head<3>() + leader_twist.tail<3>().cross(target.translation() - X_WL.translation());
  Vector6 F = F_share;
  F.head<3>() += k.stiffness * (target.translation() - X_WG.translation()) + k.damping * (v_target - twist.head<3>());
  F.tail<3>() += k.rotational_stiffness * rotationError(target.linear(), X_WG.linear()) +
                 k.rotational_damping * (leader_twist.tail<3>() - twist.tail<3>());
  out.torques[i].noalias() = data.shares[i].J_WC.transpose() * F;
}

// The object's pose and twist as the grasp frames say (each grasp's held offset to the COM frame), averaged.
struct ObjectEstimate {
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
};

template <int N>
ObjectEstimate estimateObject(const ControllerModel<N>& model, const ControllerData<N>& data,
                              const ControlOutput<N>& out) {
  const int n = static_cast<int>(model.arms.size());
  ObjectEstimate e;
  Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
  Eigen::Quaterniond first;
  for (int i = 0; i < n; ++i) {
    const Eigen::Isometry3d X_WC = model::graspPose(model.arms[i], data.arms[i]) * data.X_GC_held[i];
    Eigen::Quaterniond q(X_WC.linear());
    if (i == 0) first = q;
    if (q.dot(first) < 0.0) q.coeffs() = -q.coeffs();
    q_sum += q.coeffs();
    e.p += X_WC.translation() / n;
  }
  e.q.coeffs() = q_sum.normalized();
  for (int i = 0; i < n; ++i) {
    const Vector6 twist = data.shares[i].J_WC * data.arms[i].qd;
    e.w += twist.tail<3>() / n;
    e.v += (twist.head<3>() + twist.tail<3>().cross(e.p - out.p_WG.col(i))) / n;
  }
  return e;
}

// What a scheme holds from its first cooperative cycle: the grasp frames against the measured object's COM
// frame (where the grasp plan puts them), against the leader's, and each grasp's distance to their centroid.
template <int N>
void holdGraspFrames(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in) {
  const int n = static_cast<int>(model.arms.size());
  const Eigen::Isometry3d X_WC = pose(in.object.p_WC, in.object.q_WO);
  const Eigen::Isometry3d X_WL = model::graspPose(model.arms[0], data.arms[0]);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) centroid += model::graspPose(model.arms[i], data.arms[i]).translation() / n;
  for (int i = 0; i < n; ++i) {
    const Eigen::Isometry3d X_WG = model::graspPose(model.arms[i], data.arms[i]);
    data.X_CG_held[i] = X_WC.inverse() * X_WG;
    data.X_LG_held[i] = X_WL.inverse() * X_WG;
    data.X_GC_held[i] = X_WG.inverse() * X_WC;
    data.spring_rest[i] = (centroid - X_WG.translation()).norm();
    data.arm_integral[i].setZero();
  }
  data.scheme_started = true;
}

// The object impedance's grasp wrenches: the impedance's wrench about the estimated COM, distributed, and
// each grasp's squeeze spring toward the grasps' centroid (pre-loaded so that its force at the held
// distance is the asked squeeze: the first member's tension, compression).
template <int N>
void objectImpedance(const ControllerModel<N>& model, ControllerData<N>& data, const DesiredState& d,
                     ControlOutput<N>& out) {
  const int n = static_cast<int>(model.arms.size());
  const Impedance& k = model.gains.object_impedance;
  const ObjectEstimate e = estimateObject(model, data, out);
  const double m = model.object.mass;
  Vector6 W;
  W.head<3>() = m * (d.a - model.g_W) + k.stiffness * (d.p - e.p) + k.damping * (d.v - e.v);
  W.tail<3>() = model.object.I_C * d.alpha +
                k.rotational_stiffness * rotationError(d.q_WO.toRotationMatrix(), e.q.toRotationMatrix()) +
                k.rotational_damping * (d.w - e.w);
  data.grasp.update(out.p_WG, e.p, out.z_WG);
  if (model.gains.load_distribution == LoadDistribution::kPseudoInverse)
    minimumNormWrenches(data.grasp, W, out.f_cmd, out.m_cmd);
  else
    data.grasp.solve(W, grasp::GraspTypes<N>::Tensions::Zero(out.tensions.size()),
                     grasp::GraspTypes<N>::InternalMoments::Zero(out.moments.size()), out.f_cmd, out.m_cmd);
  const double squeeze = out.tensions.size() > 0 ? std::max(0.0, -out.tensions[0]) : 0.0;
  const double preload = model.gains.squeeze_stiffness > 0.0 ? squeeze / model.gains.squeeze_stiffness : 0.0;
  Eigen::Vector3d centroid = out.p_WG.rowwise().sum() / n;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d to_centre = centroid - out.p_WG.col(i);
    const double length = to_centre.norm();
    if (length < 1e-9) continue;
    const Eigen::Vector3d u = to_centre / length;
    const Vector6 twist = data.shares[i].J_WC * data.arms[i].qd;
    const double stretch = length - (data.spring_rest[i] - preload);
    const double closing = -u.dot(twist.head<3>() - e.v);  // the spring's lengthening rate, sign as stretch
    out.f_cmd.template segment<3>(3 * i) +=
        (model.gains.squeeze_stiffness * stretch + model.gains.squeeze_damping * closing) * u;
  }
  out.F_plus = W;
}

}  // namespace

template <int N>
void schemeWrenches(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
                    const Setpoint<N>& setpoint, double dt, ControlOutput<N>& out) {
  const int n = static_cast<int>(model.arms.size());
  const ControllerGains& gains = model.gains;
  // Each arm's terms at its own grasp point (its operational space: shares[i].J_WC is the grasp Jacobian).
  for (int i = 0; i < n; ++i)
    if (!model::armTerms(model.arms[i], data.arms[i], out.p_WG.col(i), data.shares[i], data.bias_z))
      out.model_ok = false;
  if (!out.model_ok) return;
  if (!data.scheme_started) holdGraspFrames(model, data, in);
  // The squeeze asked (what the run compares the internal forces with) and the constant grip.
  out.tensions = memberTensions(setpoint, data.grasp.memberCount());
  if (out.tensions.size() != data.grasp.memberCount()) throw grasp::GraspError("a tension setpoint of the wrong size");
  out.moments = setpoint.internal_moments;
  for (int i = 0; i < n; ++i) out.grip[i] = gripperForce(model, i);
  out.f_cmd.resize(3 * n);
  out.m_cmd.resize(3 * n);
  if (gains.scheme == Scheme::kObjectImpedance) return objectImpedance(model, data, out.desired, out);
  Vector6 F_share = Vector6::Zero();  // each arm's equal share of the object's weight, at its grasp point
  F_share.head<3>() = -model.object.mass * model.g_W / n;
  out.F_plus.setZero();
  for (int i = 0; i < n; ++i) {
    if (gains.scheme == Scheme::kLeaderFollower && i > 0)
      followLeader(model, data, i, F_share, out);
    else
      trackGrasp(model, data, i, carried(out.desired, data.X_CG_held[i]), F_share, dt, out);
    out.f_cmd.template segment<3>(3 * i) = F_share.head<3>();
    out.m_cmd.template segment<3>(3 * i).setZero();
    out.F_plus += F_share;
  }
}

template <int N>
void schemeTorques(const ControllerModel<N>& model, ControllerData<N>& data, ControlOutput<N>& out) {
  for (std::size_t i = 0; i < model.arms.size(); ++i) {
    const model::RobotModel& robot = model.arms[i];
    const model::RobotData& arm = data.arms[i];
    ArmVector& tau = out.torques[i];
    if (model.gains.scheme == Scheme::kObjectImpedance) {  // the grasp wrench through the grasp Jacobian
      Vector6 w;
      w << out.f_cmd.template segment<3>(3 * i), out.m_cmd.template segment<3>(3 * i);
      // plus what the arm spends on its own motion along the desired path, Lambda_i a_Gi + mu_i (feed-forward)
      const DesiredState g = carried(out.desired, data.X_CG_held[i]);
      Vector6 a;
      a << g.a, g.alpha;
      w += data.shares[i].LambdaInv.solve(a + data.shares[i].bias);
      tau.noalias() = data.shares[i].J_WC.transpose() * w;
    }
    tau += arm.g;
    if (robot.armDof() > 6) {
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

template void minimumNormWrenches<2>(const grasp::GraspMatrix<2>&, const Vector6&, grasp::GraspTypes<2>::Stacked&,
                                     grasp::GraspTypes<2>::Stacked&);
template void minimumNormWrenches<kAnyArms>(const grasp::GraspMatrix<kAnyArms>&, const Vector6&,
                                            grasp::GraspTypes<kAnyArms>::Stacked&,
                                            grasp::GraspTypes<kAnyArms>::Stacked&);
#define COOPMANIP_SCHEME_STAGES(N)                                                                              \
  template void schemeWrenches<N>(const ControllerModel<N>&, ControllerData<N>&, const Measurement<N>&,         \
                                  const Setpoint<N>&, double, ControlOutput<N>&);                               \
  template void schemeTorques<N>(const ControllerModel<N>&, ControllerData<N>&, ControlOutput<N>&);
COOPMANIP_SCHEME_STAGES(2)
COOPMANIP_SCHEME_STAGES(kAnyArms)
#undef COOPMANIP_SCHEME_STAGES

}  // namespace coopmanip::control
