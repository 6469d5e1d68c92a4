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
