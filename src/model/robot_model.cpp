#include "coopmanip/model/robot_model.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <regex>

#include "model/mjcf_loading.hpp"
#include "model/recursive_dynamics.hpp"

namespace coopmanip::model {

namespace {

Eigen::Matrix3d rotationOfQuat(const mjtNum* quat_wxyz) {
  return Eigen::Quaterniond(quat_wxyz[0], quat_wxyz[1], quat_wxyz[2], quat_wxyz[3])
      .normalized()
      .toRotationMatrix();
}

Eigen::Map<const Eigen::Vector3d> vec3(const mjtNum* p) { return Eigen::Map<const Eigen::Vector3d>(p); }

// MuJoCo stores xmat row-major.
Eigen::Matrix3d rotationOfXmat(const mjtNum* xmat) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(xmat);
}

}  // namespace

namespace {

// The arm's MJCF without its geoms: the controller needs the kinematic tree, the inertias and the sites, not
// collision or visual shapes, and mj_kinematics would place every geom every cycle. Masses come from the
// explicit <inertial> elements, so dropping the geoms changes no dynamics (checked: a body without an
// <inertial> would lose its geom-derived mass, so such files are refused).
std::string withoutGeoms(const std::string& mjcf_path) {
  const std::optional<std::string> text = detail::readText(mjcf_path);
  if (!text) throw ModelError("cannot read arm model " + mjcf_path);
  static const std::regex geom(R"re(<geom\b[^>]*/>)re");
  return detail::withKinematicsSizes(std::regex_replace(*text, geom, ""));
}

// The stack (mjtNums) of the twin's data. It runs the kinematics, the inertia and the bias forces, which use
// a few nv-sized scratch arrays (measured: 96 for 7 joints, 132 for 9), not the contact solver's stack MuJoCo
// sizes by default (1.3 M, 10 MB an arm, cleared on every mj_makeData: what a study's cases paid to start).
int twinStack(int nv) { return 1000 + 100 * nv * nv; }

MjModelPtr loadWithoutGeoms(const std::string& mjcf_path) {
  std::string error;
  MjModelPtr model = detail::loadMjcfText(mjcf_path, withoutGeoms(mjcf_path), error);
  if (!model) throw ModelError("cannot load arm model " + mjcf_path + ": " + error);
  return model;
}

// A = L L^T for the arm's (dense, small) joint-space inertia; L row-major n x n, lower, with 1 / L_jj stored
// on the diagonal.
void factorInPlace(int n, double* L) {
  for (int j = 0; j < n; ++j) {
    double diag = L[j * n + j];
    for (int k = 0; k < j; ++k) diag -= L[j * n + k] * L[j * n + k];
    // A is positive definite for any finite q; a non-finite measurement makes this NaN, which propagates to
    // the torques, where the safety monitor catches it (so no assert: bad input must not abort).
    const double inv = 1.0 / std::sqrt(diag);
    L[j * n + j] = inv;  // the diagonal holds 1 / L_jj: the solves multiply instead of dividing
    for (int i = j + 1; i < n; ++i) {
      double v = L[i * n + j];
      for (int k = 0; k < j; ++k) v -= L[i * n + k] * L[j * n + k];
      L[i * n + j] = v * inv;
    }
  }
}

// True when `body` is `root` or below it.
bool inSubtree(const mjModel* m, int body, int root) {
  for (int b = body; b > 0; b = m->body_parentid[b])
    if (b == root) return true;
  return false;
}

}  // namespace

RobotModel::RobotModel(const std::string& mjcf_path, const Eigen::Isometry3d& X_WB,
                       const Eigen::Vector3d& g_W, const ArmNames& names, const ArmVector& torque_limits)
    : X_WB_(X_WB), X_BW_(X_WB.inverse()) {
  model_ = loadWithoutGeoms(mjcf_path);
  model_->nstack = twinStack(model_->nv);
  readFullModel(mjcf_path, names);
  indexJoints(mjcf_path, names);
  readLimits(mjcf_path, torque_limits);
  // The arm's MuJoCo world is its base frame: gravity in base axes.
  const Eigen::Vector3d g_B = X_WB.linear().transpose() * g_W;
  for (int k = 0; k < 3; ++k) model_->opt.gravity[k] = g_B[k];
}

// What only the model with its geoms says: every body's own inertial, the actuators' torque limits, the pads.
void RobotModel::readFullModel(const std::string& mjcf_path, const ArmNames& names) {
  // Every body must carry its own <inertial>: without geoms MuJoCo would otherwise see a massless body.
  const std::optional<std::string> text = detail::readText(mjcf_path);
  if (!text) throw ModelError("cannot read arm model " + mjcf_path);
  std::string error;
  MjModelPtr full = detail::loadMjcfText(mjcf_path, detail::withKinematicsSizes(*text), error);
  if (!full) throw ModelError("cannot load arm model " + mjcf_path + ": " + error);
  for (int b = 1; b < full->nbody; ++b)
    if (std::abs(full->body_mass[b] - model_->body_mass[b]) > 1e-12 * (1.0 + full->body_mass[b]))
      throw ModelError(mjcf_path + ": body '" + mj_id2name(full.get(), mjOBJ_BODY, b) +
                       "' takes its mass from its geoms; give it an <inertial>");
  // What the model says a joint's torque may be: its actuators' force range or a motor's control range,
  // through the gear.
  torque_limits_.setConstant(full->nv, std::numeric_limits<double>::infinity());
  for (int a = 0; a < full->nu; ++a) {
    if (full->actuator_trntype[a] != mjTRN_JOINT) continue;
    const int dof = full->jnt_dofadr[full->actuator_trnid[2 * a]];
    const double gear = std::abs(full->actuator_gear[6 * a]);
    const double* force = full->actuator_forcerange + 2 * a;
    const double* ctrl = full->actuator_ctrlrange + 2 * a;
    double limit = std::numeric_limits<double>::infinity();
    if (full->actuator_forcelimited[a])
      limit = gear * std::max(std::abs(force[0]), std::abs(force[1]));
    else if (full->actuator_ctrllimited[a] && full->actuator_gaintype[a] == mjGAIN_FIXED &&
             full->actuator_biastype[a] == mjBIAS_NONE)
      limit = gear * std::abs(full->actuator_gainprm[mjNGAIN * a]) *
              std::max(std::abs(ctrl[0]), std::abs(ctrl[1]));
    torque_limits_[dof] = std::min(torque_limits_[dof], limit);
  }
  // The hand's pads: geoms that collide with the object (contype or conaffinity bit 0) on the end effector
  // or below it, placed at the model's reference pose (fingers open) in end-effector axes.
  const int ee = mj_name2id(full.get(), mjOBJ_BODY, names.end_effector_body.c_str());
  if (ee >= 0) {
    full->nstack = twinStack(full->nv);  // kinematics only
    MjDataPtr d(mj_makeData(full.get()));
    mj_kinematics(full.get(), d.get());
    const Eigen::Matrix3d R_WE = rotationOfXmat(d->xmat + 9 * ee);
    const Eigen::Vector3d p_WE = vec3(d->xpos + 3 * ee);
    for (int g = 0; g < full->ngeom; ++g) {
      if (!((full->geom_contype[g] | full->geom_conaffinity[g]) & 1)) continue;
      bool below_ee = false;
      for (int b = full->geom_bodyid[g]; b > 0 && !below_ee; b = full->body_parentid[b]) below_ee = b == ee;
      if (!below_ee) continue;
      Pad pad;
      pad.body = full->geom_bodyid[g];
      pad.on_hand = pad.body == ee;
      pad.p_E = R_WE.transpose() * (vec3(d->geom_xpos + 3 * g) - p_WE);
      pad.R_E = R_WE.transpose() * rotationOfXmat(d->geom_xmat + 9 * g);
      const int type = full->geom_type[g];
      pad.shape = type == mjGEOM_BOX       ? PadShape::kBox
                  : type == mjGEOM_SPHERE  ? PadShape::kSphere
                  : type == mjGEOM_CAPSULE ? PadShape::kCapsule
                                           : PadShape::kOther;
      pad.size = vec3(full->geom_size + 3 * g);
      pads_.push_back(pad);
    }
  }
}

// The end effector, grasp and wrist sites, the hand's bodies, the gripper and the finger joints.
void RobotModel::indexJoints(const std::string& mjcf_path, const ArmNames& names) {
  const mjModel* m = model_.get();
  if (m->nv < 1 || m->nv > kMaxArmDof)
    throw ModelError(mjcf_path + ": an arm needs 1 to " + std::to_string(kMaxArmDof) +
                     " joints, this one has " + std::to_string(m->nv));
  if (m->nq != m->nv)
    throw ModelError(mjcf_path + ": an arm may have hinge and slide joints only (no ball or free joints)");
  ee_body_ = mj_name2id(m, mjOBJ_BODY, names.end_effector_body.c_str());
  if (ee_body_ < 0) throw ModelError(mjcf_path + ": no body named '" + names.end_effector_body + "'");
  const int site = mj_name2id(m, mjOBJ_SITE, names.grasp_site.c_str());
  if (site < 0) throw ModelError(mjcf_path + ": no site named '" + names.grasp_site + "'");
  if (m->site_bodyid[site] != ee_body_)
    throw ModelError(mjcf_path + ": site '" + names.grasp_site + "' must sit on body '" +
                     names.end_effector_body + "'");
  p_EG_ = vec3(m->site_pos + 3 * site);
  if (!names.wrist_site.empty()) wrist_site_ = mj_name2id(m, mjOBJ_SITE, names.wrist_site.c_str());
  if (wrist_site_ >= 0) {
    const int hand = m->site_bodyid[wrist_site_];
    for (int b = 1; b < m->nbody; ++b)
      if (inSubtree(m, b, hand)) hand_bodies_.push_back(b);
  }
  joint_passive_only_ = m->ntendon == 0 && m->opt.density == 0.0 && m->opt.viscosity == 0.0;
  if (auto tree = detail::treeOf(m)) tree_ = std::make_shared<const detail::Tree>(std::move(*tree));
  R_EG_ = rotationOfQuat(m->site_quat + 4 * site);
  if (!names.gripper_joint.empty()) {
    const int joint = mj_name2id(m, mjOBJ_JOINT, names.gripper_joint.c_str());
    if (joint < 0) throw ModelError(mjcf_path + ": no joint named '" + names.gripper_joint + "'");
    gripper_dof_ = m->jnt_dofadr[joint];
  }
  // The fingers: the gripper joint and every joint below the end-effector body; the arm's joints come first.
  arm_dof_ = m->nv;
  for (int j = 0; j < m->njnt; ++j) {
    const bool below_ee = inSubtree(m, m->body_parentid[m->jnt_bodyid[j]], ee_body_);  // its body under the hand
    const int dof = m->jnt_dofadr[j];
    if (dof == gripper_dof_ || below_ee)
      arm_dof_ = std::min(arm_dof_, dof);
    else if (arm_dof_ < m->nv)
      throw ModelError(mjcf_path + ": joint '" + mj_id2name(m, mjOBJ_JOINT, j) +
                       "' of the arm comes after a finger joint; the fingers' joints must come last");
  }
  if (arm_dof_ < 1) throw ModelError(mjcf_path + ": the arm has no joint of its own, only fingers");
}

// The joints' ranges, speed limits (custom numeric velocity_limits) and torque limits (given, or the model's).
void RobotModel::readLimits(const std::string& mjcf_path, const ArmVector& torque_limits) {
  const mjModel* m = model_.get();
  q_min_.setConstant(m->nv, -std::numeric_limits<double>::infinity());
  q_max_.setConstant(m->nv, std::numeric_limits<double>::infinity());
  for (int j = 0; j < m->njnt; ++j) {
    if (!m->jnt_limited[j]) continue;
    q_min_[m->jnt_dofadr[j]] = m->jnt_range[2 * j];
    q_max_[m->jnt_dofadr[j]] = m->jnt_range[2 * j + 1];
  }
  qd_max_.setConstant(m->nv, std::numeric_limits<double>::infinity());
  if (const int id = mj_name2id(m, mjOBJ_NUMERIC, "velocity_limits"); id >= 0) {
    const int size = m->numeric_size[id];
    if (size != arm_dof_ && size != m->nv)
      throw ModelError(mjcf_path + ": custom numeric 'velocity_limits' has " + std::to_string(size) +
                       " values; expected one per arm joint (" + std::to_string(arm_dof_) +
                       ") or per joint (" + std::to_string(m->nv) + ")");
    for (int k = 0; k < size; ++k) {
      const double v = m->numeric_data[m->numeric_adr[id] + k];
      if (!(v > 0.0)) throw ModelError(mjcf_path + ": a velocity limit that is not positive");
      qd_max_[k] = v;
    }
  }
  if (torque_limits.size() == 1)
    torque_limits_.setConstant(m->nv, torque_limits[0]);
  else if (torque_limits.size() == m->nv)
    torque_limits_ = torque_limits;
  else if (torque_limits.size() != 0)
    throw ModelError(mjcf_path + ": " + std::to_string(torque_limits.size()) + " torque limits for " +
                     std::to_string(m->nv) + " joints (one, or one per joint)");
  if (!(torque_limits_.array() > 0.0).all())
    throw ModelError(mjcf_path + ": a torque limit that is not positive");
}

RobotData::RobotData(const RobotModel& model) : mj(mj_makeData(model.mj())) {
  if (!mj) throw ModelError("MuJoCo could not allocate data for an arm model");
  const int n = model.dof();
  q.setZero(n);
  qd.setZero(n);
  g.setZero(n);
  h.setZero(n);
}

void updateWithMuJoCo(const RobotModel& model, RobotData& data) {
  const mjModel* m = model.mj();
  mjData* d = data.mj.get();
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_crb(m, d);
  mj_fullM(m, data.L.data(), d->qM);  // the full symmetric matrix, factored in place by update
  mj_comVel(m, d);
  mj_rne(m, d, 0, data.h.data());
}

void update(const RobotModel& model, RobotData& data, const ArmVector& q, const ArmVector& qd) {
  const mjModel* m = model.mj();
  mjData* d = data.mj.get();
  assert(q.size() == m->nv && qd.size() == m->nv);
  data.q = q;
  data.qd = qd;
  mju_copy(d->qpos, q.data(), m->nq);
  mju_copy(d->qvel, qd.data(), m->nv);
  if (const detail::Tree* tree = model.tree()) {
    // Our own recursive pass: the same fields as MuJoCo's stages below in half the instructions
    // (BM_ArmStages; tests/model/recursive_dynamics_test.cpp checks every field against MuJoCo's).
    detail::treeStages(m, *tree, d, data.L.data(), data.h.data());
  } else {
    updateWithMuJoCo(model, data);
  }
  factorInPlace(m->nv, data.L.data());
  // Passive joint forces (the gripper's damping, any springs) are forces the arm's torques must also
  // overcome.
  if (model.jointPassiveOnly()) {  // what mj_passive computes for a chain without tendons or fluid, directly
    for (int j = 0; j < m->njnt; ++j) {
      const int dof = m->jnt_dofadr[j], adr = m->jnt_qposadr[j];
      data.h[dof] +=
          m->dof_damping[dof] * d->qvel[dof] + m->jnt_stiffness[j] * (d->qpos[adr] - m->qpos_spring[adr]);
    }
  } else {
    mj_passive(m, d);
    for (int j = 0; j < m->nv; ++j) data.h[j] -= d->qfrc_passive[j];
  }
  // Gravity alone, from the subtree masses and COMs (no second RNE pass): the torque that holds joint j's
  // subtree up is axis . ((c_subtree - anchor) x (-m_subtree g)) for a hinge, axis . (-m_subtree g) for a
  // slide.
  const Eigen::Map<const Eigen::Vector3d> gravity(m->opt.gravity);
  for (int j = 0; j < m->njnt; ++j) {
    const int body = m->jnt_bodyid[j];
    const Eigen::Vector3d lift = -m->body_subtreemass[body] * gravity;
    const Eigen::Map<const Eigen::Vector3d> axis(d->xaxis + 3 * j);
    const int dof = m->jnt_dofadr[j];
    if (m->jnt_type[j] == mjJNT_SLIDE) {
      data.g[dof] = axis.dot(lift);
    } else {
      const Eigen::Vector3d lever = vec3(d->subtree_com + 3 * body) - vec3(d->xanchor + 3 * j);
      data.g[dof] = axis.dot(lever.cross(lift));
    }
  }
}

Eigen::Isometry3d linkPose(const RobotModel& model, const RobotData& data, int body) {
  const mjData* d = data.mj.get();
  Eigen::Isometry3d X_BL = Eigen::Isometry3d::Identity();
  X_BL.linear() = rotationOfXmat(d->xmat + 9 * body);
  X_BL.translation() = vec3(d->xpos + 3 * body);
  return model.X_WB() * X_BL;
}

Eigen::Isometry3d graspPose(const RobotModel& model, const RobotData& data) {
  const mjData* d = data.mj.get();
  const int ee = model.endEffectorBody();
  const Eigen::Matrix3d R_WE = model.X_WB().linear() * rotationOfXmat(d->xmat + 9 * ee);
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  X_WG.linear() = R_WE * model.R_EG();
  X_WG.translation() = model.X_WB() * vec3(d->xpos + 3 * ee) + R_WE * model.p_EG();
  return X_WG;
}

void jacobian(const RobotModel& model, const RobotData& data, int body, const Eigen::Vector3d& p_W,
              ArmJacobian& J_W) {
  const mjModel* m = model.mj();
  const mjData* d = data.mj.get();
  const int n = m->nv;
  J_W.setZero(6, n);
  // What mj_jac computes, straight into world axes: for each dof up the body's chain, the com-based motion
  // subspace [s_ang; s_lin] moved from the root's subtree COM to the point, v = s_lin + s_ang x (p - c).
  const Eigen::Matrix3d& R_WB = model.X_WB().linear();
  const Eigen::Vector3d offset = model.X_BW() * p_W - vec3(d->subtree_com + 3 * m->body_rootid[body]);
  while (body > 0 && m->body_dofnum[body] == 0) body = m->body_parentid[body];
  if (body == 0) return;
  double* J = J_W.data();  // row-major 6 x n
  for (int k = m->body_dofadr[body] + m->body_dofnum[body] - 1; k >= 0; k = m->dof_parentid[k]) {
    const Eigen::Vector3d s_ang = vec3(d->cdof + 6 * k);
    const Eigen::Vector3d v = R_WB * (vec3(d->cdof + 6 * k + 3) + s_ang.cross(offset));
    const Eigen::Vector3d w = R_WB * s_ang;
    for (int r = 0; r < 3; ++r) {
      J[r * n + k] = v[r];
      J[(r + 3) * n + k] = w[r];
    }
  }
}

Vector6 biasAcceleration(const RobotModel& model, const RobotData& data, int body,
                         const Eigen::Vector3d& p_W) {
  const mjModel* m = model.mj();
  const mjData* d = data.mj.get();
  // MuJoCo's com-based spatial quantities [angular; linear] about the subtree COM of the body's root.
  const Eigen::Vector3d c_B = vec3(d->subtree_com + 3 * m->body_rootid[body]);
  const Eigen::Vector3d p_B = model.X_BW() * p_W;
  const Eigen::Vector3d r = p_B - c_B;
  // The body's spatial acceleration at qddot = 0: the sum of cdof_dot qdot over every joint up the chain.
  Vector6 cacc = Vector6::Zero();  // [angular; linear], com-based
  for (int b = body; b > 0; b = m->body_parentid[b])
    for (int k = m->body_dofadr[b]; k < m->body_dofadr[b] + m->body_dofnum[b]; ++k)
      cacc += Eigen::Map<const Vector6>(d->cdof_dot + 6 * k) * d->qvel[k];
  const Eigen::Vector3d alpha = cacc.head<3>();
  const Eigen::Vector3d a_c = cacc.tail<3>();
  const Eigen::Vector3d w = vec3(d->cvel + 6 * body);
  const Eigen::Vector3d v_p = vec3(d->cvel + 6 * body + 3) + w.cross(r);
  const Eigen::Vector3d a_p = a_c + alpha.cross(r) + w.cross(v_p);  // spatial to classical
  const Eigen::Matrix3d& R_WB = model.X_WB().linear();
  Vector6 out;
  out << R_WB * a_p, R_WB * alpha;
  return out;
}

void solveFactorRows(const RobotModel& model, const RobotData& data, const ArmJacobian& Y, ArmJacobian& X) {
  const int n = model.dof();
  X.resize(6, n);
  const double* L = data.L.data();
  // All six right-hand sides at once: six independent multiply-add chains instead of one long one.
  const double* y = Y.data();
  double* x = X.data();
  for (int i = 0; i < n; ++i) {  // L z = y
    double v[6];
    for (int r = 0; r < 6; ++r) v[r] = y[r * n + i];
    for (int k = 0; k < i; ++k) {
      const double l = L[i * n + k];
      for (int r = 0; r < 6; ++r) v[r] -= l * x[r * n + k];
    }
    for (int r = 0; r < 6; ++r) x[r * n + i] = v[r] * L[i * n + i];
  }
}

void solveMassRows(const RobotModel& model, const RobotData& data, const ArmJacobian& Y, ArmJacobian& X) {
  solveFactorRows(model, data, Y, X);
  const int n = model.dof();
  const double* L = data.L.data();
  double* x = X.data();
  for (int i = n - 1; i >= 0; --i) {  // L^T x = z
    double v[6];
    for (int r = 0; r < 6; ++r) v[r] = x[r * n + i];
    for (int k = i + 1; k < n; ++k) {
      const double l = L[k * n + i];
      for (int r = 0; r < 6; ++r) v[r] -= l * x[r * n + k];
    }
    for (int r = 0; r < 6; ++r) x[r * n + i] = v[r] * L[i * n + i];
  }
}

void solveFactor(const RobotModel& model, const RobotData& data, const ArmVector& b, ArmVector& x) {
  const int n = model.dof();
  const double* L = data.L.data();
  x.resize(n);
  for (int i = 0; i < n; ++i) {
    double v = b[i];
    for (int k = 0; k < i; ++k) v -= L[i * n + k] * x[k];
    x[i] = v * L[i * n + i];
  }
}

void multiplyMass(const RobotModel& model, const RobotData& data, const ArmVector& x, ArmVector& out) {
  const mjModel* m = model.mj();
  out.resize(m->nv);
  mj_mulM(m, data.mj.get(), out.data(), x.data());
}

}  // namespace coopmanip::model
