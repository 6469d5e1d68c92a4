#include "coopmanip/model/robot_model.hpp"

#include <array>
#include <cassert>

namespace coopmanip::model {

namespace {

Eigen::Matrix3d rotationOfQuat(const mjtNum* quat_wxyz) {
  return Eigen::Quaterniond(quat_wxyz[0], quat_wxyz[1], quat_wxyz[2], quat_wxyz[3]).normalized().toRotationMatrix();
}

Eigen::Map<const Eigen::Vector3d> vec3(const mjtNum* p) { return Eigen::Map<const Eigen::Vector3d>(p); }

// MuJoCo stores xmat row-major.
Eigen::Matrix3d rotationOfXmat(const mjtNum* xmat) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(xmat);
}

}  // namespace

RobotModel::RobotModel(const std::string& mjcf_path, const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& g_W,
                       const ArmNames& names)
    : X_WB_(X_WB) {
  std::array<char, 1024> error{};
  model_.reset(mj_loadXML(mjcf_path.c_str(), nullptr, error.data(), static_cast<int>(error.size())));
  if (!model_) throw ModelError("cannot load arm model " + mjcf_path + ": " + error.data());
  const mjModel* m = model_.get();
  if (m->nv < 1 || m->nv > kMaxArmDof)
    throw ModelError(mjcf_path + ": an arm needs 1 to " + std::to_string(kMaxArmDof) + " joints, this one has " +
                     std::to_string(m->nv));
  if (m->nq != m->nv)
    throw ModelError(mjcf_path + ": an arm may have hinge and slide joints only (no ball or free joints)");
  ee_body_ = mj_name2id(m, mjOBJ_BODY, names.end_effector_body.c_str());
  if (ee_body_ < 0) throw ModelError(mjcf_path + ": no body named '" + names.end_effector_body + "'");
  const int site = mj_name2id(m, mjOBJ_SITE, names.grasp_site.c_str());
  if (site < 0) throw ModelError(mjcf_path + ": no site named '" + names.grasp_site + "'");
  if (m->site_bodyid[site] != ee_body_)
    throw ModelError(mjcf_path + ": site '" + names.grasp_site + "' must sit on body '" + names.end_effector_body +
                     "'");
  p_EG_ = vec3(m->site_pos + 3 * site);
  R_EG_ = rotationOfQuat(m->site_quat + 4 * site);
  if (!names.gripper_joint.empty()) {
    const int joint = mj_name2id(m, mjOBJ_JOINT, names.gripper_joint.c_str());
    if (joint < 0) throw ModelError(mjcf_path + ": no joint named '" + names.gripper_joint + "'");
    gripper_dof_ = m->jnt_dofadr[joint];
  }
  // The arm's MuJoCo world is its base frame: gravity in base axes.
  const Eigen::Vector3d g_B = X_WB.linear().transpose() * g_W;
  for (int k = 0; k < 3; ++k) model_->opt.gravity[k] = g_B[k];
}

RobotData::RobotData(const RobotModel& model) : mj(mj_makeData(model.mj())) {
  if (!mj) throw ModelError("MuJoCo could not allocate data for an arm model");
  const int n = model.dof();
  q.setZero(n);
  qd.setZero(n);
  g.setZero(n);
  h.setZero(n);
  zeros.setZero(n);
}

void update(const RobotModel& model, RobotData& data, const ArmVector& q, const ArmVector& qd) {
  const mjModel* m = model.mj();
  mjData* d = data.mj.get();
  assert(q.size() == m->nv && qd.size() == m->nv);
  data.q = q;
  data.qd = qd;
  mju_copy(d->qpos, q.data(), m->nq);
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_crb(m, d);
  mj_factorM(m, d);
  // Gravity alone: the bias torques at zero velocity.
  mju_zero(d->qvel, m->nv);
  mj_comVel(m, d);
  mj_rne(m, d, 0, data.g.data());
  // Everything at the measured velocity, and the bias accelerations (qacc stays zero in this data).
  mju_copy(d->qvel, qd.data(), m->nv);
  mj_comVel(m, d);
  mj_rne(m, d, 0, data.h.data());
  // Passive joint forces (the gripper's damping, any springs) are forces the arm's torques must also overcome.
  mj_passive(m, d);
  for (int j = 0; j < m->nv; ++j) data.h[j] -= d->qfrc_passive[j];
  mj_rnePostConstraint(m, d);
}

Eigen::Isometry3d linkPose(const RobotModel& model, const RobotData& data, int body) {
  const mjData* d = data.mj.get();
  Eigen::Isometry3d X_BL = Eigen::Isometry3d::Identity();
  X_BL.linear() = rotationOfXmat(d->xmat + 9 * body);
  X_BL.translation() = vec3(d->xpos + 3 * body);
  return model.X_WB() * X_BL;
}

Eigen::Isometry3d graspPose(const RobotModel& model, const RobotData& data) {
  Eigen::Isometry3d X_EG = Eigen::Isometry3d::Identity();
  X_EG.linear() = model.R_EG();
  X_EG.translation() = model.p_EG();
  return linkPose(model, data, model.endEffectorBody()) * X_EG;
}

void jacobian(const RobotModel& model, const RobotData& data, int body, const Eigen::Vector3d& p_W,
              ArmJacobian& J_W) {
  const mjModel* m = model.mj();
  const int n = m->nv;
  const Eigen::Vector3d p_B = model.X_WB().inverse() * p_W;
  ArmJacobian J_B(6, n);
  mj_jac(m, data.mj.get(), J_B.data(), J_B.data() + 3 * n, p_B.data(), body);
  const Eigen::Matrix3d& R_WB = model.X_WB().linear();
  J_W.resize(6, n);
  J_W.topRows<3>().noalias() = R_WB * J_B.topRows<3>();
  J_W.bottomRows<3>().noalias() = R_WB * J_B.bottomRows<3>();
}

Vector6 biasAcceleration(const RobotModel& model, const RobotData& data, int body, const Eigen::Vector3d& p_W) {
  const mjModel* m = model.mj();
  const mjData* d = data.mj.get();
  // MuJoCo's com-based spatial quantities [angular; linear] about the subtree COM of the body's root.
  const Eigen::Vector3d c_B = vec3(d->subtree_com + 3 * m->body_rootid[body]);
  const Eigen::Vector3d p_B = model.X_WB().inverse() * p_W;
  const Eigen::Vector3d r = p_B - c_B;
  // The world's cacc carries -gravity (MuJoCo's trick for gravity in the recursion): take it out.
  const Eigen::Vector3d alpha = vec3(d->cacc + 6 * body) - vec3(d->cacc);
  const Eigen::Vector3d a_c = vec3(d->cacc + 6 * body + 3) - vec3(d->cacc + 3);
  const Eigen::Vector3d w = vec3(d->cvel + 6 * body);
  const Eigen::Vector3d v_p = vec3(d->cvel + 6 * body + 3) + w.cross(r);
  const Eigen::Vector3d a_p = a_c + alpha.cross(r) + w.cross(v_p);  // spatial to classical
  const Eigen::Matrix3d& R_WB = model.X_WB().linear();
  Vector6 out;
  out << R_WB * a_p, R_WB * alpha;
  return out;
}

void solveMassRows(const RobotModel& model, const RobotData& data, const ArmJacobian& Y, ArmJacobian& X) {
  const mjModel* m = model.mj();
  X.resize(6, m->nv);
  mj_solveM(m, data.mj.get(), X.data(), Y.data(), 6);
}

void multiplyMass(const RobotModel& model, const RobotData& data, const ArmVector& x, ArmVector& out) {
  const mjModel* m = model.mj();
  out.resize(m->nv);
  mj_mulM(m, data.mj.get(), out.data(), x.data());
}

}  // namespace coopmanip::model
