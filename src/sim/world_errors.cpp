// The model errors: where the simulated world departs from what the scenario (and so the controller)
// believes, applied after every override.

#include "sim/world_internal.hpp"

namespace coopmanip::sim::detail {

void applyModelErrors(const WorldConfig& config, const WorldModel& world, mjModel* m) {
  const ModelErrors& e = config.errors;
  if (!e.arm_mass.empty() && e.arm_mass.size() != 1 && e.arm_mass.size() != world.arms.size())
    throw SimError(config.scene_name + ": errors.arm_mass has " + std::to_string(e.arm_mass.size()) + " factors for " +
                   std::to_string(world.arms.size()) + " arms (one, or one per arm)");
  if (e.object_mass != 1.0) {
    m->body_mass[world.object_body] *= e.object_mass;
    for (int k = 0; k < 3; ++k) m->body_inertia[3 * world.object_body + k] *= e.object_mass;
  }
  for (int k = 0; k < 3; ++k) m->body_ipos[3 * world.object_body + k] += e.object_com[k];
  // The object starts elsewhere than the scenario put it: moved (world) and turned about the vertical.
  mjtNum* q0 = m->qpos0 + world.object_qpos;
  for (int k = 0; k < 3; ++k) q0[k] += e.object_shift[k];
  if (e.object_yaw != 0.0) {
    const Eigen::Quaterniond turned =
        Eigen::Quaterniond(Eigen::AngleAxisd(e.object_yaw, Eigen::Vector3d::UnitZ())) *
        Eigen::Quaterniond(q0[3], q0[4], q0[5], q0[6]);
    q0[3] = turned.w();
    q0[4] = turned.x();
    q0[5] = turned.y();
    q0[6] = turned.z();
  }
  if (e.friction != 1.0) {
    for (int g : frictionGeoms(world, m)) m->geom_friction[3 * g] *= e.friction;
  }
  for (std::size_t i = 0; i < world.arms.size(); ++i) {
    const double factor = e.arm_mass.empty() ? 1.0 : e.arm_mass[e.arm_mass.size() == 1 ? 0 : i];
    if (factor != 1.0)
      for (int b = 1; b < m->nbody; ++b)
        if (inSubtree(m, b, world.arms[i].mount_body)) {
          m->body_mass[b] *= factor;
          for (int k = 0; k < 3; ++k) m->body_inertia[3 * b + k] *= factor;
        }
    if (e.joint_friction != 0.0)
      for (std::size_t j = 0; j < world.arms[i].dof.size(); ++j)
        if (const int body = m->jnt_bodyid[m->dof_jntid[world.arms[i].dof[j]]];
            body == world.arms[i].ee_body || !inSubtree(m, body, world.arms[i].ee_body))  // the fingers are below it
          m->dof_frictionloss[world.arms[i].dof[j]] += e.joint_friction;
  }
}

}  // namespace coopmanip::sim::detail
