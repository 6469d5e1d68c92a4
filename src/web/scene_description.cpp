#include "web/scene_description.hpp"

#include <string>

#include "coopmanip/control/internal_forces.hpp"

namespace coopmanip::web {

namespace {

const char* geomTypeName(int type) {
  switch (type) {
    case mjGEOM_PLANE:
      return "plane";
    case mjGEOM_SPHERE:
      return "sphere";
    case mjGEOM_CAPSULE:
      return "capsule";
    case mjGEOM_ELLIPSOID:
      return "ellipsoid";
    case mjGEOM_CYLINDER:
      return "cylinder";
    case mjGEOM_BOX:
      return "box";
    default:
      return nullptr;  // meshes, height fields: not drawn (the scenes here have none)
  }
}

nlohmann::json vec(const mjtNum* v, int n) {
  nlohmann::json a = nlohmann::json::array();
  for (int k = 0; k < n; ++k) a.push_back(v[k]);
  return a;
}

nlohmann::json rgba(const float* c) { return nlohmann::json::array({c[0], c[1], c[2], c[3]}); }

std::string name(const mjModel* m, int type, int id) {
  const char* n = mj_id2name(m, type, id);
  return n ? n : "";
}

}  // namespace

nlohmann::json sceneDescription(const mjModel* m) {
  nlohmann::json geoms = nlohmann::json::array();
  for (int g = 0; g < m->ngeom; ++g) {
    const char* type = geomTypeName(m->geom_type[g]);
    if (!type || m->geom_group[g] > 2) continue;
    const float* color = m->geom_matid[g] >= 0 ? m->mat_rgba + 4 * m->geom_matid[g] : m->geom_rgba + 4 * g;
    if (color[3] == 0.0f) continue;
    mjtNum size[3] = {m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]};
    if (m->geom_type[g] == mjGEOM_PLANE) {
      if (size[0] <= 0) size[0] = 2.5;
      if (size[1] <= 0) size[1] = 2.5;
    }
    geoms.push_back({{"name", name(m, mjOBJ_GEOM, g)},
                     {"type", type},
                     {"body", m->geom_bodyid[g]},
                     {"size", vec(size, 3)},
                     {"pos", vec(m->geom_pos + 3 * g, 3)},
                     {"quat", vec(m->geom_quat + 4 * g, 4)},
                     {"rgba", rgba(color)}});
  }
  nlohmann::json bodies = nlohmann::json::array();
  for (int b = 0; b < m->nbody; ++b) bodies.push_back(name(m, mjOBJ_BODY, b));
  nlohmann::json cameras = nlohmann::json::array();
  for (int c = 0; c < m->ncam; ++c) {
    if (m->cam_bodyid[c] != 0) continue;  // cameras on moving bodies: not offered as presets
    cameras.push_back({{"name", name(m, mjOBJ_CAMERA, c)},
                       {"pos", vec(m->cam_pos + 3 * c, 3)},
                       {"quat", vec(m->cam_quat + 4 * c, 4)},
                       {"fovy", m->cam_fovy[c]}});
  }
  return {{"geoms", geoms}, {"bodies", bodies}, {"cameras", cameras}};
}

nlohmann::json sceneDescription(const sim::LoopModel& model) {
  const mjModel* m = model.world.mj.get();
  nlohmann::json scene = sceneDescription(m);
  nlohmann::json grasps = nlohmann::json::array();
  for (std::size_t i = 0; i < model.world.arms.size(); ++i) {
    const sim::ArmIndex& arm = model.world.arms[i];
    const control::GraspContact contact = control::graspContact(model.controller.arms[i]);
    // The closing axis is the end-effector's; the grasp site sits on that body, turned by its site_quat.
    const mjtNum* q = m->site_quat + 4 * arm.grasp_site;
    const Eigen::Quaterniond q_EG(q[0], q[1], q[2], q[3]);
    const Eigen::Vector3d n_G = q_EG.conjugate() * contact.n_E;
    const bool pads = contact.has_pads && m->site_bodyid[arm.grasp_site] == arm.ee_body;
    grasps.push_back({{"closing_axis", {n_G.x(), n_G.y(), n_G.z()}},
                      {"mu", model.controller.gains.optimiser.friction},
                      {"pads", pads}});
  }
  scene["grasps"] = grasps;
  return scene;
}

}  // namespace coopmanip::web
