#pragma once

// The augmented object model (theory.md): the object plus every arm, seen at the object COM in world axes,
//   Lambda_plus xddot + mu_plus + p_plus = F_plus.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "coopmanip/model/cholesky6.hpp"
#include "coopmanip/model/robot_model.hpp"

namespace coopmanip::model {

/// Mass properties of the carried object: mass (kg) and the inertia about its COM in object axes (kg m^2).
struct ObjectInertia {
  double mass = 0.5;
  Eigen::Matrix3d I_C = Eigen::Vector3d(0.0012, 0.0012, 0.0022).asDiagonal();
};

/// Measured object state: COM position, orientation, COM velocity and angular velocity, all world.
struct ObjectState {
  Eigen::Vector3d p_WC = Eigen::Vector3d::Zero();            // m
  Eigen::Quaterniond q_WO = Eigen::Quaterniond::Identity();  // object axes in world
  Eigen::Vector3d v_WC = Eigen::Vector3d::Zero();            // m/s
  Eigen::Vector3d w_WO = Eigen::Vector3d::Zero();            // rad/s, world axes
};

/// One operational-space model at the object COM: inertia (6 x 6), Coriolis/centrifugal (6) and gravity (6)
/// forces, ordered [force; moment].
struct OperationalModel {
  Matrix6 Lambda = Matrix6::Zero();
  Vector6 mu = Vector6::Zero();
  Vector6 p = Vector6::Zero();
};

/// The object alone: Lambda_L = diag(m I, R I_C R^T), mu_L = [0; w x (I_W w)], p_L = [-m g; 0].
OperationalModel objectModel(const ObjectInertia& object, const ObjectState& state,
                             const Eigen::Vector3d& g_W);

/// What one arm contributes at the object COM: the terms the controller needs every cycle (Lambda_i never
/// formed) and, from armShare, the explicit operational model.
struct ArmShare {
  ArmJacobian J_WC;    // basic Jacobian of the end effector at the object COM, world (6 x n)
  ArmJacobian JLinvT;  // J_WC L^-T, A = L L^T the arm's joint-space inertia: J A^-1 x = JLinvT (L^-1 x)
  Cholesky6 LambdaInv;              // Lambda_i^-1 = J A^-1 J^T, factored
  Vector6 bias = Vector6::Zero();   // J A^-1 b - Jdot qdot = Lambda_i^-1 mu_i (b: the non-gravity bias torques)
  OperationalModel model;           // Lambda_i, mu_i, p_i: armShare only
};

/// Lambda_i^-1 = J A^-1 J^T = (J L^-T)(J L^-T)^T from a share's JLinvT. Allocates nothing.
Matrix6 inverseInertia(const ArmShare& share);

/// The terms of arm i at the object COM p_WC that the controller uses every cycle: J_WC, JLinvT, LambdaInv,
/// bias (share.model untouched). `data` must be up to date (update()); `scratch` ends as L^-1 b. False when
/// J A^-1 J^T is not positive definite (the arm singular there). Allocates nothing.
bool armTerms(const RobotModel& model, const RobotData& data, const Eigen::Vector3d& p_WC, ArmShare& share,
              ArmVector& scratch);

/// armTerms and the explicit model of arm i at the object COM p_WC: Lambda_i = (J A^-1 J^T)^-1, mu_i = Jbar^T b - Lambda Jdot qdot, p_i = Jbar^T
/// g, with J the end-effector Jacobian at p_WC, b the Coriolis/centrifugal and g the gravity torques. `data`
/// must be up to date (update()). Returns false, leaving `share` unusable, if the arm is singular there (J
/// A^-1 J^T not positive definite).
bool armShare(const RobotModel& model, const RobotData& data, const Eigen::Vector3d& p_WC, ArmShare& share);

/// Adds an arm's share to the augmented model.
inline void accumulate(OperationalModel& total, const OperationalModel& part) {
  total.Lambda += part.Lambda;
  total.mu += part.mu;
  total.p += part.p;
}

}  // namespace coopmanip::model
