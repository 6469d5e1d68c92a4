#pragma once

// coopmanip's own recursive algorithms for an arm twin whose bodies each carry at most one hinge or slide
// (every arm the controller models: a chain, maybe branching into fingers). One pass each, fixed-size
// 3-vectors, no heap: the forward kinematics, the subtree centres of mass, the composite-rigid-body mass
// matrix, the body velocities and the recursive Newton-Euler bias forces. They fill the mjData fields
// MuJoCo's mj_kinematics, mj_comPos, mj_crb, mj_comVel and mj_rne(flg_acc = 0) would, in MuJoCo's conventions
// (com-based spatial vectors [angular; linear] about the subtree COM of the tree's root), so that mj_jac,
// mj_mulM and the rest read them as MuJoCo's own; tests/model/ checks every field against MuJoCo's stages.
// Private to the library.

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace coopmanip::model::detail {

/// Most bodies a tree may have here (the world included).
inline constexpr int kMaxTreeBodies = 32;

struct TreeBody {
  int parent = 0;
  int jnt = -1;  // its joint; -1: welded to its parent
  int dof = -1;  // that joint's dof (= its qpos address: hinges and slides only)
  bool slide = false;
  double qpos0 = 0.0;
  Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity();  // body frame in its parent's, at the joint's qpos0
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  // A hinge's rotation in its parent's frame at angle q from qpos0 (Rodrigues): R0 + sin q R0 K + (1 - cos q)
  // R0 K^2, K the cross-product matrix of the axis; its anchor and axis in the parent's frame.
  Eigen::Matrix3d R0K = Eigen::Matrix3d::Zero(), R0K2 = Eigen::Matrix3d::Zero();
  Eigen::Vector3d anchor_parent = Eigen::Vector3d::Zero(), axis_parent = Eigen::Vector3d::UnitZ();
  bool principal_is_body = false;  // the inertia's principal axes are the body's (ximat = xmat)
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();    // the joint's, body frame
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();   // the joint's position, body frame
  Eigen::Vector3d ipos = Eigen::Vector3d::Zero();     // COM, body frame
  Eigen::Matrix3d Ri = Eigen::Matrix3d::Identity();   // principal axes of inertia, body frame
  Eigen::Vector3d inertia = Eigen::Vector3d::Zero();  // principal moments
  double mass = 0.0;
};

struct TreeSite {
  int body = 0;
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
};

struct Tree {
  std::vector<TreeBody> bodies;  // by MuJoCo body id; [0] the world
  std::vector<TreeSite> sites;
  int root = 1;  // the body under the world every other hangs from
};

/// The tree of a model, or none when a body has more than one joint, a ball or free joint, the model has more
/// than kMaxTreeBodies bodies or more than one tree under the world (then MuJoCo's stages run).
std::optional<Tree> treeOf(const mjModel* m);

/// From d->qpos and d->qvel: xpos, xmat, xipos, ximat, xanchor, xaxis, site_xpos, site_xmat, subtree_com,
/// cdof, qM, cvel and cdof_dot, as MuJoCo's stages leave them (not xquat, cinert, crb: nothing reads them);
/// the mass matrix
/// also dense in `M` (nv x nv, row-major) and the bias forces (Coriolis, centrifugal and gravity: mj_rne with
/// qacc = 0) in `bias`.
void treeStages(const mjModel* m, const Tree& tree, mjData* d, double* M, double* bias);

}  // namespace coopmanip::model::detail
