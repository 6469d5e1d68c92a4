// Building the world: the scene loaded, every arm indexed, the scenario's overrides applied, and the runs'
// data made and reset.

#include <algorithm>
#include <cmath>
#include <memory>

#include "coopmanip/sim/cameras.hpp"
#include "model/mjcf_loading.hpp"
#include "sim/world_internal.hpp"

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

namespace detail {

bool inSubtree(const mjModel* m, int body, int root) {
  for (int b = body; b > 0; b = m->body_parentid[b])
    if (b == root) return true;
  return false;
}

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

Eigen::Vector3d graspPointOnObject(const WorldModel& model, const mjData* d, int arm) {
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_WO(d->xmat + 9 * model.object_body);
  const Eigen::Map<const Eigen::Vector3d> p_WG(d->site_xpos + 3 * model.arms[arm].grasp_site);
  const Eigen::Map<const Eigen::Vector3d> p_WO(d->xpos + 3 * model.object_body);
  return R_WO.transpose() * (p_WG - p_WO);
}

std::vector<int> frictionGeoms(const WorldModel& world, const mjModel* m) {
  std::vector<int> geoms;
  for (const ArmIndex& arm : world.arms) geoms.insert(geoms.end(), arm.pad_geoms.begin(), arm.pad_geoms.end());
  for (int g = 0; g < m->body_geomnum[world.object_body]; ++g) geoms.push_back(m->body_geomadr[world.object_body] + g);
  return geoms;
}

}  // namespace detail

namespace {

using detail::inSubtree;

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

// Places every arm at its initial joint positions at rest (the object where the model put it) and runs the
// forward dynamics.
void place(const WorldModel& model, mjData* d) {
  const mjModel* m = model.mj.get();
  mj_resetData(m, d);
  for (const ArmIndex& arm : model.arms)
    for (std::size_t j = 0; j < arm.qpos.size(); ++j) d->qpos[arm.qpos[j]] = arm.q0[static_cast<int>(j)];
  mj_forward(m, d);
}

// The wrist's force and torque sensors of an arm (both, or the arm has none).
void findWristSensors(const mjModel* m, const std::string& file, const CellArm& cell_arm, ArmIndex& arm) {
  const std::string& site_name = cell_arm.names.wrist_site;
  if (site_name.empty()) return;
  const int site = mj_name2id(m, mjOBJ_SITE, (cell_arm.name + "_" + site_name).c_str());
  arm.wrist_site = site;
  for (int k = 0; site >= 0 && k < m->nsensor; ++k) {
    if (m->sensor_objtype[k] != mjOBJ_SITE || m->sensor_objid[k] != site) continue;
    if (m->sensor_type[k] == mjSENS_FORCE) arm.wrist_force = m->sensor_adr[k];
    if (m->sensor_type[k] == mjSENS_TORQUE) arm.wrist_torque = m->sensor_adr[k];
  }
  if ((arm.wrist_force < 0) != (arm.wrist_torque < 0))
    throw SimError(file + ": arm '" + cell_arm.name + "': its wrist site '" + site_name +
                   "' has a force or a torque sensor but not both");
}

// The arm's joints (hinges and slides below its mount, the gripper's among them) and its pads.
void findJoints(const mjModel* m, const std::string& file, const CellArm& cell_arm, int gripper_joint,
                ArmIndex& arm) {
  const std::string& prefix = cell_arm.name;
  for (int j = 0; j < m->njnt; ++j) {
    if (!inSubtree(m, m->jnt_bodyid[j], arm.mount_body)) continue;
    if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE)
      throw SimError(file + ": arm '" + prefix + "' may have hinge and slide joints only");
    if (j == gripper_joint) arm.gripper = static_cast<int>(arm.qpos.size());
    arm.qpos.push_back(m->jnt_qposadr[j]);
    arm.dof.push_back(m->jnt_dofadr[j]);
  }
  if (arm.qpos.empty() || arm.qpos.size() > static_cast<std::size_t>(model::kMaxArmDof))
    throw SimError(file + ": arm '" + prefix + "' has " + std::to_string(arm.qpos.size()) + " joints (1 to " +
                   std::to_string(model::kMaxArmDof) + " allowed)");
  if (cell_arm.q0.size() != static_cast<Eigen::Index>(arm.qpos.size()))
    throw SimError(file + ": arm '" + prefix + "': " + std::to_string(cell_arm.q0.size()) +
                   " initial joint positions for its " + std::to_string(arm.qpos.size()) + " joints");
  for (int g = 0; g < m->ngeom; ++g)
    if (inSubtree(m, m->geom_bodyid[g], arm.mount_body) && (m->geom_contype[g] || m->geom_conaffinity[g]))
      arm.pad_geoms.push_back(g);
}

// One arm of the world: its bodies, site, sensors, joints, pads and grasp weld (on for the weld grasp, its
// pads' collisions off; off for the friction grasp).
ArmIndex indexArm(mjModel* m, const std::string& file, const CellArm& cell_arm, GraspType grasp) {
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
  findWristSensors(m, file, cell_arm, arm);
  findJoints(m, file, cell_arm, names.gripper_joint.empty() ? -1 : need(mjOBJ_JOINT, names.gripper_joint, "joint"),
             arm);
  arm.q0 = cell_arm.q0;
  arm.weld = mj_name2id(m, mjOBJ_EQUALITY, (prefix + "_grasp").c_str());
  if (grasp == GraspType::kWeld) {
    if (arm.weld < 0 || m->eq_type[arm.weld] != mjEQ_WELD)
      throw SimError(file + ": the weld grasp needs a <weld name=\"" + prefix + "_grasp\"> equality");
    m->eq_active[arm.weld] = 1;
    for (int g : arm.pad_geoms) m->geom_contype[g] = m->geom_conaffinity[g] = 0;
  } else if (arm.weld >= 0) {
    m->eq_active[arm.weld] = 0;
  }
  return arm;
}

// The scenario's overrides: the pads' and the object's friction, the object's mass, the timestep, impratio.
void applyOverrides(const WorldConfig& config, const WorldModel& world, mjModel* m) {
  const int object = world.object_body;
  if (config.friction) {
    for (int g : detail::frictionGeoms(world, m)) m->geom_friction[3 * g] = *config.friction;
  }
  if (config.object_mass) {
    const double scale = *config.object_mass / m->body_mass[object];
    m->body_mass[object] = *config.object_mass;
    for (int k = 0; k < 3; ++k) m->body_inertia[3 * object + k] *= scale;
  }
  if (config.timestep) m->opt.timestep = *config.timestep;
  if (config.impratio) m->opt.impratio = *config.impratio;
}

// Derived constants (subtree masses, ...) after the overrides, the mounts' poses, and for the weld grasp the
// welds' relative poses (MuJoCo fixed them at compile time, at q = 0) from the initial placement.
void settle(WorldModel& world) {
  mjModel* m = world.mj.get();
  model::MjDataPtr scratch(mj_makeData(m));
  mj_setConst(m, scratch.get());
  mj_kinematics(m, scratch.get());
  for (ArmIndex& arm : world.arms) {
    const mjtNum* q = scratch->xquat + 4 * arm.mount_body;
    arm.base_W.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    arm.base_W.translation() = Eigen::Map<const Eigen::Vector3d>(scratch->xpos + 3 * arm.mount_body);
  }
  // The cell's cameras framed on the cell at its initial pose.
  for (const ArmIndex& arm : world.arms)
    for (std::size_t j = 0; j < arm.qpos.size(); ++j) scratch->qpos[arm.qpos[j]] = arm.q0[static_cast<int>(j)];
  mj_kinematics(m, scratch.get());
  applyCameras(m, frameCellCameras(m, scratch.get(), world.object_body, world.ground_geom));
  if (world.grasp != GraspType::kWeld) return;
  place(world, scratch.get());
  for (const ArmIndex& arm : world.arms) detail::holdRelativePose(m, scratch.get(), arm.weld);
}

}  // namespace

WorldModel::WorldModel(const WorldConfig& config) : grasp(config.grasp) {
  const std::string& file = config.scene_name;
  // The wrist sensor correction (wrist_sensor.cpp) and the stick's per-run model copy are MuJoCo 2.2.2's.
  if (mj_version() != kMujocoVersion)
    throw SimError("MuJoCo " + std::to_string(mj_version() / 100) + "." + std::to_string(mj_version() / 10 % 10) +
                   "." + std::to_string(mj_version() % 10) +
                   " is loaded; coopmanip's simulation is written for MuJoCo 2.2.2 (Debian's libmujoco-dev)");
  mj = loadFromString(file, config.scene_xml);
  mjModel* m = mj.get();
  object_body = requireId(m, mjOBJ_BODY, config.object_body, file, "body");
  const int object_joint = m->body_jntadr[object_body];
  if (m->body_jntnum[object_body] != 1 || m->jnt_type[object_joint] != mjJNT_FREE)
    throw SimError(file + ": body '" + config.object_body + "' needs exactly one free joint");
  object_qpos = m->jnt_qposadr[object_joint];
  object_dof = m->jnt_dofadr[object_joint];
  if (m->body_geomnum[object_body] < 1) throw SimError(file + ": the object has no geom");
  ground_geom = mj_name2id(m, mjOBJ_GEOM, "ground");
  if (config.arms.empty() || config.arms.size() > static_cast<std::size_t>(kMaxArms))
    throw SimError(file + ": a world has 1 to " + std::to_string(kMaxArms) + " arms, " +
                   std::to_string(config.arms.size()) + " were named");
  for (const CellArm& cell_arm : config.arms) arms.push_back(indexArm(m, file, cell_arm, grasp));
  applyOverrides(config, *this, m);
  believed_object_mass = m->body_mass[object_body];
  push = config.push;
  stick = config.stick;
  stick.enabled = stick.enabled && grasp == GraspType::kFriction &&
                  std::all_of(arms.begin(), arms.end(), [&](const ArmIndex& a) {
                    return a.weld >= 0 && m->eq_type[a.weld] == mjEQ_WELD &&
                           m->eq_obj1id[a.weld] == a.ee_body && m->eq_obj2id[a.weld] == object_body;
                  });
  detail::applyModelErrors(config, *this, m);
  settle(*this);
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

void reset(const WorldModel& model, WorldData& data) {
  place(model, data.mj.get());
  ++data.steps;  // the grasp sums are of an earlier state
  data.warnings_seen.fill(0);
  pushObject(data, Eigen::Vector3d::Zero(), -1.0);
  data.push_force.setZero();
  if (data.stick_model) {
    for (const ArmIndex& arm : model.arms) data.stick_model->eq_active[arm.weld] = 0;
    data.sticking.fill(false);
    for (std::size_t i = 0; i < model.arms.size(); ++i)
      data.p_OG_last[i] = detail::graspPointOnObject(model, data.mj.get(), static_cast<int>(i));
    data.stick_engagements = data.stick_releases = 0;
  }
}

}  // namespace coopmanip::sim
