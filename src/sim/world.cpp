#include "coopmanip/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "model/mjcf_loading.hpp"

namespace coopmanip::sim {

std::string_view graspTypeName(GraspType type) { return type == GraspType::kWeld ? "weld" : "friction"; }

bool parseGraspType(std::string_view name, GraspType& type) {
  if (name == "friction")
    type = GraspType::kFriction;
  else if (name == "weld")
    type = GraspType::kWeld;
  else
    return false;
  return true;
}

namespace {

model::MjModelPtr loadFromString(const std::string& virtual_name, const std::string& xml) {
  std::string error;
  model::MjModelPtr model = model::detail::loadMjcfText(virtual_name, xml, error);
  if (!model) throw SimError(virtual_name + ": " + error);
  return model;
}

int requireId(const mjModel* m, mjtObj type, const std::string& name, const std::string& file,
              const char* what) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw SimError(file + ": no " + what + " named '" + name + "'");
  return id;
}

bool inSubtree(const mjModel* m, int body, int root) {
  for (int b = body; b > 0; b = m->body_parentid[b])
    if (b == root) return true;
  return false;
}

}  // namespace

namespace {

// Places every arm at its initial joint positions at rest (the object where the model put it) and runs the
// forward dynamics.
void place(const WorldModel& model, mjData* d) {
  const mjModel* m = model.mj.get();
  mj_resetData(m, d);
  for (const ArmIndex& arm : model.arms)
    for (std::size_t j = 0; j < arm.qpos.size(); ++j) d->qpos[arm.qpos[j]] = arm.q0[static_cast<int>(j)];
  mj_forward(m, d);
}

}  // namespace

WorldModel::WorldModel(const WorldConfig& config) : grasp(config.grasp) {
  const std::string& file = config.scene_name;
  mj = loadFromString(file, config.scene_xml);
  mjModel* m = mj.get();
  object_body = requireId(m, mjOBJ_BODY, config.object_body, file, "body");
  const int object_joint = m->body_jntadr[object_body];
  if (m->body_jntnum[object_body] != 1 || m->jnt_type[object_joint] != mjJNT_FREE)
    throw SimError(file + ": body '" + config.object_body + "' needs exactly one free joint");
  object_qpos = m->jnt_qposadr[object_joint];
  object_dof = m->jnt_dofadr[object_joint];
  if (m->body_geomnum[object_body] < 1) throw SimError(file + ": the object has no geom");

  if (config.arms.empty() || config.arms.size() > static_cast<std::size_t>(kMaxArms))
    throw SimError(file + ": a world has 1 to " + std::to_string(kMaxArms) + " arms, " +
                   std::to_string(config.arms.size()) + " were named");
  for (const CellArm& cell_arm : config.arms) {
    const std::string& prefix = cell_arm.name;
    const model::ArmNames& names = cell_arm.names;
    ArmIndex arm;
    arm.prefix = prefix;
    const auto need = [&](mjtObj type, const std::string& name, const char* what) {
      const int id = mj_name2id(m, type, (prefix + "_" + name).c_str());
      if (id < 0)
        throw SimError(file + ": arm '" + prefix + "': its model " + cell_arm.model_file + " has no " + what +
                       " named '" + name + "'");
      return id;
    };
    arm.mount_body = requireId(m, mjOBJ_BODY, prefix, file, "mount body");
    arm.ee_body = need(mjOBJ_BODY, names.end_effector_body, "body");
    arm.grasp_site = need(mjOBJ_SITE, names.grasp_site, "site");
    // Wrist sensing: a force and a torque sensor on the wrist site (both, or the arm has none).
    if (!names.wrist_site.empty()) {
      const int site = mj_name2id(m, mjOBJ_SITE, (prefix + "_" + names.wrist_site).c_str());
      for (int k = 0; site >= 0 && k < m->nsensor; ++k) {
        if (m->sensor_objtype[k] != mjOBJ_SITE || m->sensor_objid[k] != site) continue;
        if (m->sensor_type[k] == mjSENS_FORCE) arm.wrist_force = m->sensor_adr[k];
        if (m->sensor_type[k] == mjSENS_TORQUE) arm.wrist_torque = m->sensor_adr[k];
      }
      if ((arm.wrist_force < 0) != (arm.wrist_torque < 0))
        throw SimError(file + ": arm '" + prefix + "': its wrist site '" + names.wrist_site +
                       "' has a force or a torque sensor but not both");
    }
    const int gripper_joint =
        names.gripper_joint.empty() ? -1 : need(mjOBJ_JOINT, names.gripper_joint, "joint");
    for (int j = 0; j < m->njnt; ++j) {
      if (!inSubtree(m, m->jnt_bodyid[j], arm.mount_body)) continue;
      if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE)
        throw SimError(file + ": arm '" + prefix + "' may have hinge and slide joints only");
      if (j == gripper_joint) arm.gripper = static_cast<int>(arm.qpos.size());
      arm.qpos.push_back(m->jnt_qposadr[j]);
      arm.dof.push_back(m->jnt_dofadr[j]);
    }
    if (arm.qpos.empty() || arm.qpos.size() > static_cast<std::size_t>(model::kMaxArmDof))
      throw SimError(file + ": arm '" + prefix + "' has " + std::to_string(arm.qpos.size()) +
                     " joints (1 to " + std::to_string(model::kMaxArmDof) + " allowed)");
    if (cell_arm.q0.size() != static_cast<Eigen::Index>(arm.qpos.size()))
      throw SimError(file + ": arm '" + prefix + "': " + std::to_string(cell_arm.q0.size()) +
                     " initial joint positions for its " + std::to_string(arm.qpos.size()) + " joints");
    arm.q0 = cell_arm.q0;
    for (int g = 0; g < m->ngeom; ++g)
      if (inSubtree(m, m->geom_bodyid[g], arm.mount_body) && (m->geom_contype[g] || m->geom_conaffinity[g]))
        arm.pad_geoms.push_back(g);
    arm.weld = mj_name2id(m, mjOBJ_EQUALITY, (prefix + "_grasp").c_str());
    if (config.grasp == GraspType::kWeld) {
      if (arm.weld < 0 || m->eq_type[arm.weld] != mjEQ_WELD)
        throw SimError(file + ": the weld grasp needs a <weld name=\"" + prefix + "_grasp\"> equality");
      m->eq_active[arm.weld] = 1;
      for (int g : arm.pad_geoms) m->geom_contype[g] = m->geom_conaffinity[g] = 0;
    } else if (arm.weld >= 0) {
      m->eq_active[arm.weld] = 0;
    }
    arms.push_back(std::move(arm));
  }

  if (config.friction) {
    std::vector<int> geoms;
    for (const ArmIndex& arm : arms) geoms.insert(geoms.end(), arm.pad_geoms.begin(), arm.pad_geoms.end());
    for (int g = 0; g < m->body_geomnum[object_body]; ++g) geoms.push_back(m->body_geomadr[object_body] + g);
    for (int g : geoms) m->geom_friction[3 * g] = *config.friction;
  }
  if (config.object_mass) {
    const double scale = *config.object_mass / m->body_mass[object_body];
    m->body_mass[object_body] = *config.object_mass;
    for (int k = 0; k < 3; ++k) m->body_inertia[3 * object_body + k] *= scale;
  }
  if (config.timestep) m->opt.timestep = *config.timestep;
  if (config.impratio) m->opt.impratio = *config.impratio;
  believed_object_mass = m->body_mass[object_body];
  push = config.push;
  // The model errors: the simulated world departs from the scenario here, after every override.
  const ModelErrors& e = config.errors;
  if (!e.arm_mass.empty() && e.arm_mass.size() != 1 && e.arm_mass.size() != arms.size())
    throw SimError(file + ": errors.arm_mass has " + std::to_string(e.arm_mass.size()) + " factors for " +
                   std::to_string(arms.size()) + " arms (one, or one per arm)");
  if (e.object_mass != 1.0) {
    m->body_mass[object_body] *= e.object_mass;
    for (int k = 0; k < 3; ++k) m->body_inertia[3 * object_body + k] *= e.object_mass;
  }
  for (int k = 0; k < 3; ++k) m->body_ipos[3 * object_body + k] += e.object_com[k];
  if (e.friction != 1.0) {
    std::vector<int> geoms;
    for (const ArmIndex& arm : arms) geoms.insert(geoms.end(), arm.pad_geoms.begin(), arm.pad_geoms.end());
    for (int g = 0; g < m->body_geomnum[object_body]; ++g) geoms.push_back(m->body_geomadr[object_body] + g);
    for (int g : geoms) m->geom_friction[3 * g] *= e.friction;
  }
  for (std::size_t i = 0; i < arms.size(); ++i) {
    const double factor = e.arm_mass.empty() ? 1.0 : e.arm_mass[e.arm_mass.size() == 1 ? 0 : i];
    if (factor != 1.0)
      for (int b = 1; b < m->nbody; ++b)
        if (inSubtree(m, b, arms[i].mount_body)) {
          m->body_mass[b] *= factor;
          for (int k = 0; k < 3; ++k) m->body_inertia[3 * b + k] *= factor;
        }
    if (e.joint_friction != 0.0)
      for (std::size_t j = 0; j < arms[i].dof.size(); ++j)
        if (const int body = m->jnt_bodyid[m->dof_jntid[arms[i].dof[j]]];
            body == arms[i].ee_body || !inSubtree(m, body, arms[i].ee_body))  // the fingers are below it
          m->dof_frictionloss[arms[i].dof[j]] += e.joint_friction;
  }
  // Derived constants (subtree masses, ...) after the overrides, and the mounts' poses.
  model::MjDataPtr scratch(mj_makeData(m));
  mj_setConst(m, scratch.get());
  mj_kinematics(m, scratch.get());
  for (ArmIndex& arm : arms) {
    const mjtNum* q = scratch->xquat + 4 * arm.mount_body;
    arm.base_W.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    arm.base_W.translation() = Eigen::Map<const Eigen::Vector3d>(scratch->xpos + 3 * arm.mount_body);
  }
  if (grasp == GraspType::kWeld) {
    // MuJoCo fixed the welds' relative poses at compile time (q = 0): take them from the initial placement.
    place(*this, scratch.get());
    const mjData* d = scratch.get();
    for (const ArmIndex& arm : arms) {
      const int b1 = arm.ee_body, b2 = object_body;
      mjtNum* eq = m->eq_data + mjNEQDATA * arm.weld;
      mjtNum dp[3], q1inv[4];
      mju_sub3(dp, d->xpos + 3 * b2, d->xpos + 3 * b1);
      mju_rotVecMatT(eq + 3, dp, d->xmat + 9 * b1);  // body2 position in body1 axes
      mju_negQuat(q1inv, d->xquat + 4 * b1);
      mju_mulQuat(eq + 6, q1inv, d->xquat + 4 * b2);  // body2 orientation relative to body1
      mju_zero3(eq);                                  // anchor at body2's origin
    }
  }
}

void weldPose(const WorldModel& model, int arm, Eigen::Vector3d& p_EO, Eigen::Quaterniond& q_EO) {
  const mjtNum* eq = model.mj->eq_data + mjNEQDATA * model.arms[arm].weld;
  p_EO = Eigen::Vector3d(eq[3], eq[4], eq[5]);
  q_EO = Eigen::Quaterniond(eq[6], eq[7], eq[8], eq[9]);
}

WorldData::WorldData(const WorldModel& model) : mj(mj_makeData(model.mj.get())) {
  if (!mj) throw SimError("MuJoCo could not allocate the world's data");
}

void reset(const WorldModel& model, WorldData& data) {
  place(model, data.mj.get());
  data.warnings_seen.fill(0);
}

void setTorques(const WorldModel& model, WorldData& data, int arm, const model::ArmVector& tau) {
  const ArmIndex& a = model.arms[arm];
  for (std::size_t j = 0; j < a.dof.size(); ++j) data.mj->qfrc_applied[a.dof[j]] = tau[static_cast<int>(j)];
}

std::string_view step(const WorldModel& model, WorldData& data) {
  mjData* d = data.mj.get();
  const Push& push = model.push;
  if (push.duration > 0.0) {
    const bool on = d->time >= push.at - 1e-12 && d->time < push.at + push.duration - 1e-12;
    for (int k = 0; k < 3; ++k) d->xfrc_applied[6 * model.object_body + k] = on ? push.force[k] : 0.0;
  }
  mj_step(model.mj.get(), d);
  std::string_view warning;
  for (int k = 0; k < mjNWARNING; ++k) {
    if (d->warning[k].number == data.warnings_seen[k]) continue;
    data.warnings_seen[k] = d->warning[k].number;
    switch (k) {
      case mjWARN_BADQACC:
        warning = "MuJoCo: bad number in qacc, the simulator reset its state";
        break;
      case mjWARN_BADQVEL:
        warning = "MuJoCo: bad number in qvel, the simulator reset its state";
        break;
      case mjWARN_BADQPOS:
        warning = "MuJoCo: bad number in qpos, the simulator reset its state";
        break;
      case mjWARN_BADCTRL:
        warning = "MuJoCo: bad number in ctrl";
        break;
      case mjWARN_CONTACTFULL:
        warning = "MuJoCo: contact buffer full";
        break;
      case mjWARN_CNSTRFULL:
        warning = "MuJoCo: constraint buffer full";
        break;
      case mjWARN_INERTIA:
        warning = "MuJoCo: bad inertia";
        break;
      default:
        warning = "MuJoCo: warning";
        break;
    }
  }
  return warning;
}

void armState(const WorldModel& model, const WorldData& data, int arm, control::ArmState& state) {
  const ArmIndex& a = model.arms[arm];
  const int n = static_cast<int>(a.qpos.size());
  state.q.resize(n);
  state.qd.resize(n);
  for (int j = 0; j < n; ++j) {
    state.q[j] = data.mj->qpos[a.qpos[j]];
    state.qd[j] = data.mj->qvel[a.dof[j]];
  }
}

bool wristReading(const WorldModel& model, const WorldData& data, int arm, control::WristReading& reading) {
  const ArmIndex& a = model.arms[arm];
  if (a.wrist_force < 0) return false;
  const mjtNum* f = data.mj->sensordata + a.wrist_force;
  const mjtNum* t = data.mj->sensordata + a.wrist_torque;
  reading.force = Eigen::Vector3d(f[0], f[1], f[2]);
  reading.torque = Eigen::Vector3d(t[0], t[1], t[2]);
  return true;
}

void objectState(const WorldModel& model, const WorldData& data, model::ObjectState& state) {
  const mjtNum* qpos = data.mj->qpos + model.object_qpos;
  const mjtNum* qvel = data.mj->qvel + model.object_dof;
  state.p_WC = Eigen::Vector3d(qpos[0], qpos[1], qpos[2]);
  state.q_WO = Eigen::Quaterniond(qpos[3], qpos[4], qpos[5], qpos[6]);
  state.v_WC = Eigen::Vector3d(qvel[0], qvel[1], qvel[2]);
  const Eigen::Quaterniond q = state.q_WO.norm() > 0 ? state.q_WO.normalized() : state.q_WO;
  state.w_WO = q * Eigen::Vector3d(qvel[3], qvel[4], qvel[5]);  // free joint: angular velocity in body axes
}

namespace {

int armOfBody(const WorldModel& model, int body) {
  const mjModel* m = model.mj.get();
  for (std::size_t i = 0; i < model.arms.size(); ++i)
    if (inSubtree(m, body, model.arms[i].mount_body)) return static_cast<int>(i);
  return -1;
}

Eigen::Map<const Eigen::Vector3d> vec3(const mjtNum* p) { return Eigen::Map<const Eigen::Vector3d>(p); }

}  // namespace

void graspWrenches(const WorldModel& model, const WorldData& data, std::vector<GraspWrench>& wrenches) {
  const mjModel* m = model.mj.get();
  const mjData* d = data.mj.get();
  for (std::size_t i = 0; i < model.arms.size(); ++i) {
    GraspWrench& w = wrenches[i];
    w = GraspWrench{};
    w.p_WG = vec3(d->site_xpos + 3 * model.arms[i].grasp_site);
    const mjtNum* R = d->site_xmat + 9 * model.arms[i].grasp_site;
    w.z_W = Eigen::Vector3d(R[2], R[5], R[8]);
  }
  if (model.grasp == GraspType::kFriction) {
    std::array<Eigen::Vector3d, kMaxArms> tangential;  // per arm, world (N)
    for (auto& t : tangential) t.setZero();
    for (int c = 0; c < d->ncon; ++c) {
      const mjContact& con = d->contact[c];
      const int b1 = m->geom_bodyid[con.geom1], b2 = m->geom_bodyid[con.geom2];
      double sign;  // MuJoCo's contact force acts on geom2, along the normal from geom1 to geom2
      int arm;
      if (b2 == model.object_body) {
        sign = 1.0;
        arm = armOfBody(model, b1);
      } else if (b1 == model.object_body) {
        sign = -1.0;
        arm = armOfBody(model, b2);
      } else {
        continue;
      }
      if (arm < 0) continue;
      mjtNum local[6];
      mj_contactForce(m, d, c, local);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> frame(
          con.frame);  // rows: n, t1, t2
      const Eigen::Vector3d f_W = sign * (frame.transpose() * Eigen::Vector3d(local[0], local[1], local[2]));
      GraspWrench& w = wrenches[arm];
      w.f_W += f_W;
      w.m_W += (vec3(con.pos) - w.p_WG).cross(f_W);
      ++w.contacts;
      // Friction use, aggregated per grasp: |sum of tangential forces| / sum of mu * normal force. Per
      // contact point it means little: box-box contacts split their load among 2 to 8 points arbitrarily.
      const Eigen::Vector3d n_W(con.frame[0], con.frame[1], con.frame[2]);
      w.friction_use += con.friction[0] * std::max(local[0], 0.0);  // capacity, summed (finished below)
      tangential[arm] += f_W - f_W.dot(n_W) * n_W;
    }
    for (std::size_t i = 0; i < model.arms.size(); ++i) {
      GraspWrench& w = wrenches[i];
      w.friction_use = w.friction_use > 1e-9 ? tangential[i].norm() / w.friction_use : 0.0;
    }
    return;
  }
  // Weld: the constraint rows' generalized force on the object's free joint, per weld.
  const Eigen::Vector3d p_WO = vec3(d->xpos + 3 * model.object_body);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_WO(d->xmat + 9 * model.object_body);
  const bool sparse = mj_isSparse(m);
  for (std::size_t i = 0; i < model.arms.size(); ++i) {
    double qf[6] = {0, 0, 0, 0, 0, 0};
    for (int r = 0; r < d->nefc; ++r) {
      if (d->efc_type[r] != mjCNSTR_EQUALITY || d->efc_id[r] != model.arms[i].weld) continue;
      if (sparse) {
        for (int k = 0; k < d->efc_J_rownnz[r]; ++k) {
          const int col = d->efc_J_colind[d->efc_J_rowadr[r] + k] - model.object_dof;
          if (col >= 0 && col < 6) qf[col] += d->efc_J[d->efc_J_rowadr[r] + k] * d->efc_force[r];
        }
      } else {
        for (int k = 0; k < 6; ++k) qf[k] += d->efc_J[r * m->nv + model.object_dof + k] * d->efc_force[r];
      }
    }
    GraspWrench& w = wrenches[i];
    w.f_W = Eigen::Vector3d(qf[0], qf[1], qf[2]);
    const Eigen::Vector3d m_O = R_WO * Eigen::Vector3d(qf[3], qf[4], qf[5]);  // about the body origin
    w.m_W = m_O + (p_WO - w.p_WG).cross(w.f_W);
    w.contacts = 0;
  }
}

}  // namespace coopmanip::sim
