#include "coopmanip/model/augmented_object.hpp"

#include <Eigen/Cholesky>

namespace coopmanip::model {

OperationalModel objectModel(const ObjectInertia& object, const ObjectState& state,
                             const Eigen::Vector3d& g_W) {
  OperationalModel out;
  const Eigen::Matrix3d R_WO = state.q_WO.normalized().toRotationMatrix();
  const Eigen::Matrix3d I_W = R_WO * object.I_C * R_WO.transpose();
  out.Lambda.topLeftCorner<3, 3>() = object.mass * Eigen::Matrix3d::Identity();
  out.Lambda.bottomRightCorner<3, 3>() = I_W;
  out.mu.tail<3>() = state.w_WO.cross(I_W * state.w_WO);
  out.p.head<3>() = -object.mass * g_W;
  return out;
}

Matrix6 inverseInertia(const ArmShare& share) {
  // A sum of outer products of Y's columns (Y = JLinvT): fixed 6 x 6 updates the compiler unrolls, where 21
  // dot products of run-time length went through the vectoriser's loop and remainder code.
  const int n = static_cast<int>(share.JLinvT.cols());
  const double* y = share.JLinvT.data();  // row-major 6 x n
  Matrix6 out = Matrix6::Zero();
  for (int k = 0; k < n; ++k) {
    Vector6 c;
    for (int r = 0; r < 6; ++r) c[r] = y[r * n + k];
    out.noalias() += c * c.transpose();
  }
  return out;
}

bool armTerms(const RobotModel& model, const RobotData& data, const Eigen::Vector3d& p_WC, ArmShare& share,
              ArmVector& scratch) {
  const int body = model.endEffectorBody();
  jacobian(model, data, body, p_WC, share.J_WC);
  solveFactorRows(model, data, share.J_WC, share.JLinvT);
  share.LambdaInv.compute(inverseInertia(share));
  solveFactor(model, data, data.h - data.g, scratch);
  share.bias.noalias() = share.JLinvT * scratch;
  share.bias -= biasAcceleration(model, data, body, p_WC);
  return share.LambdaInv.info() == Eigen::Success;
}

bool armShare(const RobotModel& model, const RobotData& data, const Eigen::Vector3d& p_WC, ArmShare& share) {
  ArmVector z;
  if (!armTerms(model, data, p_WC, share, z)) return false;
  for (int k = 0; k < 6; ++k) share.model.Lambda.col(k) = share.LambdaInv.solve(Vector6::Unit(k));
  share.model.mu = share.model.Lambda * share.bias;  // Jbar^T = Lambda J A^-1
  solveFactor(model, data, data.g, z);
  share.model.p = share.model.Lambda * (share.JLinvT * z);
  return true;
}

}  // namespace coopmanip::model
