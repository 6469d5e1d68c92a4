#pragma once

// The cooperative control law computed the way the course code did: dynamic-size matrices, explicit inverses
// of M and of each Lambda^-1, the dense 6N x 6N G factored by LU, for any number of arms. It is the
// independent twin of control::step in the tests and the baseline of BM_ControlStepNaive. Header-only,
// test/bench support: not library code.

#include <mujoco/mujoco.h>

#include <Eigen/Dense>
#include <vector>

#include "coopmanip/control/cooperative_controller.hpp"

namespace coopmanip::test {

struct NaiveArm {
  Eigen::MatrixXd M, Minv, J_C, J_G, Lambda, Jbar;
  Eigen::VectorXd mu, g, b;
};

/// Torques of the cooperative phase for `in`, given the twist the controller used (its filtered estimate) and
/// the time since the cooperative phase began. Uses `data` only as scratch for MuJoCo's kinematics.
template <int N>
std::vector<Eigen::VectorXd> naiveCooperativeTorques(const control::ControllerModel<N>& model,
                                                     control::ControllerData<N>& data,
                                                     const control::Measurement<N>& in,
                                                     const control::Setpoint<N>& setpoint,
                                                     const model::Vector6& twist, double t_traj) {
  const int arms = static_cast<int>(model.arms.size());
  std::vector<NaiveArm> arm(arms);
  const model::ObjectState& obj = in.object;
  Eigen::MatrixXd Lambda_plus = Eigen::MatrixXd::Zero(6, 6);
  Eigen::VectorXd mu_plus = Eigen::VectorXd::Zero(6);
  Eigen::MatrixXd p_W(3, arms), z_W(3, arms);
  for (int i = 0; i < arms; ++i) {
    const model::RobotModel& robot = model.arms[i];
    model::RobotData& rd = data.arms[i];
    model::update(robot, rd, in.arms[i].q, in.arms[i].qd);
    const int n = robot.dof();
    NaiveArm& a = arm[i];
    a.M.resize(n, n);
    mj_fullM(robot.mj(), a.M.data(), rd.mj->qM);
    a.Minv = a.M.inverse();
    model::ArmJacobian J;
    model::jacobian(robot, rd, robot.endEffectorBody(), obj.p_WC, J);
    a.J_C = J;
    const Eigen::Isometry3d X_WG = model::graspPose(robot, rd);
    p_W.col(i) = X_WG.translation();
    z_W.col(i) = X_WG.linear().col(2);
    model::jacobian(robot, rd, robot.endEffectorBody(), X_WG.translation(), J);
    a.J_G = J;
    const Eigen::MatrixXd LambdaInv = a.J_C * a.Minv * a.J_C.transpose();
    a.Lambda = LambdaInv.inverse();
    a.Jbar = a.Minv * a.J_C.transpose() * a.Lambda;
    a.g = rd.g;
    a.b = rd.h - rd.g;
    const Eigen::VectorXd Jdot_qdot = model::biasAcceleration(robot, rd, robot.endEffectorBody(), obj.p_WC);
    a.mu = a.Jbar.transpose() * a.b - a.Lambda * Jdot_qdot;
    Lambda_plus += a.Lambda;
    mu_plus += a.mu;
  }
  const model::OperationalModel L = model::objectModel(model.object, obj, model.g_W);
  const control::DesiredState d = control::sample(setpoint.trajectory, t_traj);
  Eigen::Quaterniond q_err = d.q_WO * obj.q_WO.normalized().conjugate();
  if (q_err.w() < 0) q_err.coeffs() *= -1.0;
  const Eigen::AngleAxisd aa(q_err);
  const Eigen::Vector3d e_o = aa.angle() * aa.axis();
  Eigen::VectorXd F_star(6);
  F_star << d.a + model.gains.kv * (d.v - twist.head<3>()) + model.gains.kp * (d.p - obj.p_WC),
      d.alpha + model.gains.kv * (d.w - twist.tail<3>()) + model.gains.kp * e_o;
  // The object's share through the dense G.
  grasp::GraspLayout<grasp::kDynamic> layout;
  layout.p_W = p_W;
  layout.p_WO = obj.p_WC;
  layout.z_W = z_W;
  const grasp::GraspMatrix<grasp::kDynamic> grasp(layout);
  const Eigen::MatrixXd G = grasp.G();
  Eigen::VectorXd rhs(6 * arms);
  rhs << Eigen::VectorXd(Eigen::MatrixXd(L.Lambda) * F_star + L.mu + L.p),
      Eigen::VectorXd(control::memberTensions(setpoint, grasp.memberCount())),
      Eigen::VectorXd(setpoint.internal_moments);
  const Eigen::VectorXd fm = G.fullPivLu().solve(rhs);  // [f_1; ...; f_N; m_1; ...; m_N]
  std::vector<Eigen::VectorXd> tau(arms);
  for (int i = 0; i < arms; ++i) {
    Eigen::VectorXd F_i(6);
    F_i << fm.segment<3>(3 * i), fm.segment<3>(3 * arms + 3 * i);
    tau[i] = arm[i].J_G.transpose() * F_i + arm[i].J_C.transpose() * (arm[i].Lambda * F_star + arm[i].mu) +
             arm[i].g;
    const model::RobotModel& robot = model.arms[i];
    if (robot.armDof() > 6) {  // the posture task, N^T M a0 with N = I - Jbar J, formed densely
      const int n = robot.dof();
      Eigen::VectorXd a0 = Eigen::VectorXd::Zero(n);
      const control::ControllerGains& k = model.gains;
      for (int j = 0; j < robot.armDof(); ++j) {
        const double q = in.arms[i].q[j], lo = robot.lowerLimits()[j] + k.limit_zone,
                     hi = robot.upperLimits()[j] - k.limit_zone;
        a0[j] = k.posture_kp * (data.posture[i][j] - q) - k.posture_kv * in.arms[i].qd[j] +
                (q < lo ? k.limit_kp * (lo - q) : 0.0) - (q > hi ? k.limit_kp * (q - hi) : 0.0);
      }
      Eigen::VectorXd tau0 = arm[i].M * a0;
      tau0.tail(n - robot.armDof()).setZero();
      const Eigen::MatrixXd Nt = Eigen::MatrixXd::Identity(n, n) - arm[i].J_C.transpose() * arm[i].Jbar.transpose();
      tau[i] += Nt * tau0;
    }
    if (robot.gripperDof() >= 0)
      for (int j = robot.armDof(); j < robot.dof(); ++j) tau[i][j] += model.gains.gripper_force;
  }
  return tau;
}

/// Per arm, how far the controller's torques `out` for `in` are from the twin's, relative to the largest of
/// them (plus 1 N m): what a test compares with 1e-8.
template <int N>
std::vector<double> twinMismatch(const control::ControllerModel<N>& model, control::ControllerData<N>& data,
                                 const control::Measurement<N>& in, const control::Setpoint<N>& setpoint,
                                 const control::ControlOutput<N>& out) {
  const auto naive = naiveCooperativeTorques(model, data, in, setpoint, data.twist_filtered,
                                             in.t - data.cooperative_start);
  std::vector<double> mismatch;
  for (std::size_t i = 0; i < naive.size(); ++i) {
    const Eigen::VectorXd tau = out.torques[i];
    mismatch.push_back((tau - naive[i]).cwiseAbs().maxCoeff() / (1.0 + tau.cwiseAbs().maxCoeff()));
  }
  return mismatch;
}

}  // namespace coopmanip::test
