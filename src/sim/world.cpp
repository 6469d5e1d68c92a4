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

// Sets weld `eq` of m to hold its two bodies as they are in d: anchored at body2's origin, body2's position
// and orientation in body1's frame.
void holdRelativePose(mjModel* m, const mjData* d, int eq) {
  const int b1 = m->eq_obj1id[eq], b2 = m->eq_obj2id[eq];
  mjtNum* data = m->eq_data + mjNEQDATA * eq;
  mjtNum dp[3], q1inv[4];
  mju_sub3(dp, d->xpos + 3 * b2, d->xpos + 3 * b1);
  mju_rotVecMatT(data + 3, dp, d->xmat + 9 * b1);
  mju_negQuat(q1inv, d->xquat + 4 * b1);
  mju_mulQuat(data + 6, q1inv, d->xquat + 4 * b2);
  mju_zero3(data);
}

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
      arm.wrist_site = site;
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
  stick = config.stick;
  stick.enabled = stick.enabled && grasp == GraspType::kFriction &&
                  std::all_of(arms.begin(), arms.end(), [&](const ArmIndex& a) {
                    return a.weld >= 0 && m->eq_type[a.weld] == mjEQ_WELD &&
                           m->eq_obj1id[a.weld] == a.ee_body && m->eq_obj2id[a.weld] == object_body;
                  });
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
    for (const ArmIndex& arm : arms) holdRelativePose(m, d, arm.weld);
  }
}

void weldPose(const WorldModel& model, int arm, Eigen::Vector3d& p_EO, Eigen::Quaterniond& q_EO) {
  const mjtNum* eq = model.mj->eq_data + mjNEQDATA * model.arms[arm].weld;
  p_EO = Eigen::Vector3d(eq[3], eq[4], eq[5]);
  q_EO = Eigen::Quaterniond(eq[6], eq[7], eq[8], eq[9]);
}

WorldData::WorldData(const WorldModel& model) : mj(mj_makeData(model.mj.get())) {
  if (!mj) throw SimError("MuJoCo could not allocate the world's data");
  if (model.stick.enabled) {
    stick_model.reset(mj_copyModel(nullptr, model.mj.get()));
    if (!stick_model) throw SimError("MuJoCo could not copy the world's model for sticking friction");
    for (const ArmIndex& arm : model.arms) {
      mju_copy(stick_model->eq_solref + mjNREF * arm.weld, model.stick.solref, mjNREF);
      mju_copy(stick_model->eq_solimp + mjNIMP * arm.weld, model.stick.solimp, 3);
    }
  }
  p_OG_last.fill(Eigen::Vector3d::Zero());
}

namespace {

// Each grasp point in the object's axes (m).
Eigen::Vector3d graspPointOnObject(const WorldModel& model, const mjData* d, int arm) {
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_WO(d->xmat + 9 * model.object_body);
  const Eigen::Map<const Eigen::Vector3d> p_WG(d->site_xpos + 3 * model.arms[arm].grasp_site);
  const Eigen::Map<const Eigen::Vector3d> p_WO(d->xpos + 3 * model.object_body);
  return R_WO.transpose() * (p_WG - p_WO);
}

}  // namespace

void reset(const WorldModel& model, WorldData& data) {
  place(model, data.mj.get());
  data.warnings_seen.fill(0);
  if (data.stick_model) {
    for (const ArmIndex& arm : model.arms) data.stick_model->eq_active[arm.weld] = 0;
    data.sticking.fill(false);
    for (std::size_t i = 0; i < model.arms.size(); ++i)
      data.p_OG_last[i] = graspPointOnObject(model, data.mj.get(), static_cast<int>(i));
    data.stick_engagements = data.stick_releases = 0;
  }
}

void setTorques(const WorldModel& model, WorldData& data, int arm, const model::ArmVector& tau) {
  const ArmIndex& a = model.arms[arm];
  for (std::size_t j = 0; j < a.dof.size(); ++j) data.mj->qfrc_applied[a.dof[j]] = tau[static_cast<int>(j)];
}

namespace {
void updateSticking(const WorldModel& model, WorldData& data);
}  // namespace

std::string_view step(const WorldModel& model, WorldData& data) {
  mjData* d = data.mj.get();
  const Push& push = model.push;
  if (push.duration > 0.0) {
    const bool on = d->time >= push.at - 1e-12 && d->time < push.at + push.duration - 1e-12;
    for (int k = 0; k < 3; ++k) d->xfrc_applied[6 * model.object_body + k] = on ? push.force[k] : 0.0;
  }
  mj_step(data.stick_model ? data.stick_model.get() : model.mj.get(), d);
  if (data.stick_model) updateSticking(model, data);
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

// What one gripper's contacts apply to the object, summed.
struct ContactSum {
  Eigen::Vector3d f_W = Eigen::Vector3d::Zero();         // force on the object, world (N)
  Eigen::Vector3d m_W = Eigen::Vector3d::Zero();         // moment on the object about the grasp point (N m)
  Eigen::Vector3d tangential = Eigen::Vector3d::Zero();  // the forces' parts along the contact planes (N)
  double capacity = 0.0;          // sum of mu * normal force (N): the most friction the contacts can give
  double normal = 0.0;            // sum of normal forces (N)
  double torsion_capacity = 0.0;  // sum of mu * normal force * distance from the grasp point in the contact
                                  // plane (N m): the most twist about the normal friction can give
  double reach = 0.0;             // m: the farthest contact from the grasp point
  // The contacts of the end-effector body itself (the palm, where a sticking weld attaches; not the fingers):
  Eigen::Vector3d face_push = Eigen::Vector3d::Zero();  // sum of their normal forces on the object, world (N)
  double face_mu = 0.0;                                 // their mean friction coefficient (by normal force)
  int contacts = 0;
};

// Sums every arm's contacts with the object (sums[i] for arm i, grasp points p_WG[i]).
void sumContacts(const WorldModel& model, const mjData* d, const std::array<Eigen::Vector3d, kMaxArms>& p_WG,
                 std::array<ContactSum, kMaxArms>& sums) {
  const mjModel* m = model.mj.get();
  std::array<double, kMaxArms> face_normal{};
  for (std::size_t i = 0; i < model.arms.size(); ++i) sums[i] = ContactSum{};
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    const int b1 = m->geom_bodyid[con.geom1], b2 = m->geom_bodyid[con.geom2];
    double sign;  // MuJoCo's contact force acts on geom2, along the normal from geom1 to geom2
    int arm, hand_body;
    if (b2 == model.object_body) {
      sign = 1.0;
      hand_body = b1;
    } else if (b1 == model.object_body) {
      sign = -1.0;
      hand_body = b2;
    } else {
      continue;
    }
    arm = armOfBody(model, hand_body);
    if (arm < 0) continue;
    mjtNum local[6];
    mj_contactForce(m, d, c, local);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> frame(con.frame);  // rows: n, t1, t2
    const Eigen::Vector3d f_W = sign * (frame.transpose() * Eigen::Vector3d(local[0], local[1], local[2]));
    const Eigen::Vector3d n_W(con.frame[0], con.frame[1], con.frame[2]);
    const Eigen::Vector3d r = vec3(con.pos) - p_WG[arm];
    ContactSum& sum = sums[arm];
    sum.f_W += f_W;
    sum.m_W += r.cross(f_W);
    sum.tangential += f_W - f_W.dot(n_W) * n_W;
    const double normal = std::max(local[0], 0.0);
    sum.capacity += con.friction[0] * normal;
    sum.normal += normal;
    sum.torsion_capacity += con.friction[0] * normal * (r - r.dot(n_W) * n_W).norm();
    sum.reach = std::max(sum.reach, r.norm());
    if (hand_body == model.arms[arm].ee_body) {
      sum.face_push += sign * normal * n_W;
      sum.face_mu += con.friction[0] * normal;
      face_normal[arm] += normal;
    }
    ++sum.contacts;
  }
  for (std::size_t i = 0; i < model.arms.size(); ++i)
    sums[i].face_mu = face_normal[i] > 0.0 ? sums[i].face_mu / face_normal[i] : 0.0;
}

// A sticking weld's load on its grasp, as static friction. Its force splits into a push along the palm's
// contact normal (carried as more, or less, palm pressure) and the rest, which adds to the contacts' friction.
// The grasp's whole moment splits into a twist about that normal, which friction carries, and a tilt, which
// the pads' pressure carries by shifting toward an edge.
struct StickLoad {
  double use = 0.0;                // |friction| / what the pressure (with the weld's push) allows
  double twist_use = 0.0;          // |twist| / the pads' torsional friction
  double tilt_use = 0.0;           // |tilt| / (pressure * the farthest contact's distance)
  double face_normal = 0.0;        // N: the palm's pressure with the weld's push (negative: it would pull)
};

StickLoad stickLoad(const ContactSum& c, const Eigen::Vector3d& f_weld, const Eigen::Vector3d& m_weld,
                    const Eigen::Vector3d& z_W) {
  StickLoad load;
  const double face = c.face_push.norm();
  // Without palm contacts the weld's whole force counts as friction.
  const Eigen::Vector3d n = face > 1e-9 ? Eigen::Vector3d(c.face_push / face) : z_W;
  const double push = face > 1e-9 ? f_weld.dot(n) : 0.0;
  const double capacity = c.capacity + c.face_mu * push;
  const double normal = c.normal + push;
  const auto ratio = [](double demand, double limit) {
    return limit > 1e-12 ? demand / limit : demand > 1e-12 ? 1e9 : 0.0;
  };
  load.use = ratio((c.tangential + f_weld - push * n).norm(), capacity);
  const Eigen::Vector3d moment = c.m_W + m_weld;
  load.twist_use = ratio(std::abs(moment.dot(n)), c.torsion_capacity * (c.normal > 0 ? normal / c.normal : 0));
  load.tilt_use = ratio((moment - moment.dot(n) * n).norm(), normal * c.reach);
  load.face_normal = face + push;
  return load;
}

// Weld `eq`'s constraint rows in d: their generalized force on the object's free joint (linear world,
// angular body axes), the moment of the three rotational ones alone, and their raw forces. No rows (an
// inactive weld): zeros.
struct WeldRows {
  double all[6] = {0, 0, 0, 0, 0, 0};
  Eigen::Vector3d rotational_moment = Eigen::Vector3d::Zero();  // on the object, body axes (N m)
  Eigen::Vector3d raw_rotational = Eigen::Vector3d::Zero();
};

WeldRows weldRows(const WorldModel& model, const mjData* d, int eq) {
  const mjModel* m = model.mj.get();
  WeldRows rows;
  const bool sparse = mj_isSparse(m);
  int k_row = 0;  // a weld's rows come in order: 3 translational, 3 rotational
  for (int r = 0; r < d->nefc; ++r) {
    if (d->efc_type[r] != mjCNSTR_EQUALITY || d->efc_id[r] != eq) continue;
    const bool rot = k_row++ >= 3;
    if (rot) rows.raw_rotational[k_row - 4] = d->efc_force[r];
    const auto add = [&](int col, double J) {
      rows.all[col] += J * d->efc_force[r];
      if (rot && col >= 3) rows.rotational_moment[col - 3] += J * d->efc_force[r];
    };
    if (sparse) {
      for (int k = 0; k < d->efc_J_rownnz[r]; ++k) {
        const int col = d->efc_J_colind[d->efc_J_rowadr[r] + k] - model.object_dof;
        if (col >= 0 && col < 6) add(col, d->efc_J[d->efc_J_rowadr[r] + k]);
      }
    } else {
      for (int k = 0; k < 6; ++k) add(k, d->efc_J[r * m->nv + model.object_dof + k]);
    }
  }
  return rows;
}

// What weld `eq` applies to the object, as a force (world) and a moment about p_WG (world).
void weldWrench(const WorldModel& model, const mjData* d, int eq, const Eigen::Vector3d& p_WG,
                Eigen::Vector3d& f_W, Eigen::Vector3d& m_W) {
  const WeldRows rows = weldRows(model, d, eq);
  const Eigen::Vector3d p_WO = vec3(d->xpos + 3 * model.object_body);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_WO(d->xmat + 9 * model.object_body);
  f_W = Eigen::Vector3d(rows.all[0], rows.all[1], rows.all[2]);
  const Eigen::Vector3d m_O = R_WO * Eigen::Vector3d(rows.all[3], rows.all[4], rows.all[5]);  // about the origin
  m_W = m_O + (p_WO - p_WG).cross(f_W);
}

// The grasp frame's z axis, world: the squeeze's axis.
Eigen::Vector3d graspAxis(const WorldModel& model, const mjData* d, int arm) {
  const mjtNum* R = d->site_xmat + 9 * model.arms[arm].grasp_site;
  return Eigen::Vector3d(R[2], R[5], R[8]);
}

std::array<Eigen::Vector3d, kMaxArms> graspPoints(const WorldModel& model, const mjData* d) {
  std::array<Eigen::Vector3d, kMaxArms> p;
  for (std::size_t i = 0; i < model.arms.size(); ++i) p[i] = vec3(d->site_xpos + 3 * model.arms[i].grasp_site);
  return p;
}

// After a step: releases each sticking grasp whose weld, with its contacts' friction, asks for more than the
// contacts can give; engages each grasp whose contacts stick, at the pose it has now. The forces are those
// of the step's forward pass, the poses its kinematics (before the integration).
void updateSticking(const WorldModel& model, WorldData& data) {
  mjModel* m = data.stick_model.get();
  const mjData* d = data.mj.get();
  const StickConfig& cfg = model.stick;
  const std::array<Eigen::Vector3d, kMaxArms> p_WG = graspPoints(model, d);
  std::array<ContactSum, kMaxArms> sums;
  sumContacts(model, d, p_WG, sums);
  const double dt = m->opt.timestep;
  for (std::size_t i = 0; i < model.arms.size(); ++i) {
    const ArmIndex& arm = model.arms[i];
    const ContactSum& c = sums[i];
    const Eigen::Vector3d p_OG = graspPointOnObject(model, d, static_cast<int>(i));
    const double speed = (p_OG - data.p_OG_last[i]).norm() / dt;
    data.p_OG_last[i] = p_OG;
    if (data.sticking[i]) {
      // Static friction holds while the contacts still press (half the engaging pressure: a margin against
      // chatter), the palm is pressed, the friction and the twist are inside the limit surface of the pressure
      // left (its ellipsoidal approximation) and the tilt within what shifting the pressure to the farthest
      // contact could carry.
      Eigen::Vector3d f_weld, m_weld;
      weldWrench(model, d, arm.weld, p_WG[i], f_weld, m_weld);
      const StickLoad load = stickLoad(c, f_weld, m_weld, graspAxis(model, d, static_cast<int>(i)));
      const bool holds = c.normal >= 0.5 * cfg.min_normal && load.face_normal >= 0.0 &&
                         load.use * load.use + load.twist_use * load.twist_use <= 1.0 && load.tilt_use <= 1.0;
      if (!holds) {
        m->eq_active[arm.weld] = 0;
        data.sticking[i] = false;
        ++data.stick_releases;
      }
    } else if (c.normal >= cfg.min_normal && c.tangential.norm() < cfg.engage_use * c.capacity &&
               speed < cfg.engage_speed) {
      holdRelativePose(m, d, arm.weld);  // stick where the hand is now
      m->eq_active[arm.weld] = 1;
      data.sticking[i] = true;
      ++data.stick_engagements;
    }
  }
}

}  // namespace

void graspWrenches(const WorldModel& model, const WorldData& data, std::vector<GraspWrench>& wrenches) {
  const mjData* d = data.mj.get();
  const std::array<Eigen::Vector3d, kMaxArms> p_WG = graspPoints(model, d);
  for (std::size_t i = 0; i < model.arms.size(); ++i) {
    GraspWrench& w = wrenches[i];
    w = GraspWrench{};
    w.p_WG = p_WG[i];
    w.z_W = graspAxis(model, d, static_cast<int>(i));
  }
  if (model.grasp == GraspType::kFriction) {
    std::array<ContactSum, kMaxArms> sums;
    sumContacts(model, d, p_WG, sums);
    for (std::size_t i = 0; i < model.arms.size(); ++i) {
      GraspWrench& w = wrenches[i];
      const ContactSum& c = sums[i];
      w.f_W = c.f_W;
      w.m_W = c.m_W;
      w.contacts = c.contacts;
      // Friction use, aggregated per grasp: |sum of tangential forces| / sum of mu * normal force. Per
      // contact point it means little: box-box contacts split their load among 2 to 8 points arbitrarily.
      w.friction_use = c.capacity > 1e-9 ? c.tangential.norm() / c.capacity : 0.0;
      // A sticking grasp's weld is its static friction: part of what the gripper applies. Its rows are those
      // of the step's forward pass, whether or not the weld engaged or released after it.
      if (data.stick_model) {
        Eigen::Vector3d f_weld, m_weld;
        weldWrench(model, d, model.arms[i].weld, p_WG[i], f_weld, m_weld);
        if (f_weld.squaredNorm() + m_weld.squaredNorm() > 0.0) {
          w.f_W += f_weld;
          w.m_W += m_weld;
          w.friction_use = stickLoad(c, f_weld, m_weld, w.z_W).use;
        }
        w.sticking = data.sticking[i];
      }
    }
    return;
  }
  for (std::size_t i = 0; i < model.arms.size(); ++i) {
    GraspWrench& w = wrenches[i];
    weldWrench(model, d, model.arms[i].weld, w.p_WG, w.f_W, w.m_W);
    w.contacts = 0;
  }
}

bool wristReading(const WorldModel& model, const WorldData& data, int arm, control::WristReading& reading) {
  const ArmIndex& a = model.arms[arm];
  if (a.wrist_force < 0) return false;
  const mjData* d = data.mj.get();
  const mjtNum* f = d->sensordata + a.wrist_force;
  const mjtNum* t = d->sensordata + a.wrist_torque;
  reading.force = Eigen::Vector3d(f[0], f[1], f[2]);
  reading.torque = Eigen::Vector3d(t[0], t[1], t[2]);
  // MuJoCo 2.2.2's force and torque sensors take an active weld's rotational rows' raw forces for a torque on
  // its first body (world axes) instead of the torque those rows apply (measured: docs/models.md). What a
  // real sensor reads, for a weld on this hand: that torque put right.
  const bool weld_rows = a.weld >= 0 && (model.grasp == GraspType::kWeld || data.stick_model);
  if (weld_rows) {
    const WeldRows rows = weldRows(model, d, a.weld);
    if (rows.raw_rotational.squaredNorm() > 0.0) {
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_WO(d->xmat + 9 * model.object_body);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_WS(d->site_xmat + 9 * a.wrist_site);
      reading.torque += R_WS.transpose() * (rows.raw_rotational + R_WO * rows.rotational_moment);
    }
  }
  return true;
}

}  // namespace coopmanip::sim
