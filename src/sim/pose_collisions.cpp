#include "coopmanip/sim/pose_collisions.hpp"

#include <algorithm>
#include <utility>

namespace coopmanip::sim {

namespace {

// m: an overlap shallower than this is two surfaces at rest on each other (the pads on the object), not a
// collision.
constexpr double kTouching = 5e-4;

// The arm whose mount body `body` hangs from, or -1 (the object, the floor).
int armOfBody(const WorldModel& model, int body) {
  const mjModel* m = model.mj.get();
  for (; body > 0; body = m->body_parentid[body])
    for (std::size_t i = 0; i < model.arms.size(); ++i)
      if (model.arms[i].mount_body == body) return static_cast<int>(i);
  return -1;
}

std::string geomName(const mjModel* m, int geom) {
  const char* name = mj_id2name(m, mjOBJ_GEOM, geom);
  return name ? name : "geom " + std::to_string(geom);
}

}  // namespace

std::vector<PoseCollision> poseCollisions(const WorldModel& model, WorldData& data) {
  const mjModel* m = data.stick_model ? data.stick_model.get() : model.mj.get();
  mjData* d = data.mj.get();
  mj_fwdPosition(m, d);
  std::vector<PoseCollision> found;
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& contact = d->contact[c];
    if (contact.dist > -kTouching) continue;  // within the margin, or grazing
    int g[2] = {contact.geom1, contact.geom2};
    int arm[2] = {armOfBody(model, m->geom_bodyid[g[0]]), armOfBody(model, m->geom_bodyid[g[1]])};
    const bool object[2] = {m->geom_bodyid[g[0]] == model.object_body, m->geom_bodyid[g[1]] == model.object_body};
    if (arm[0] < 0) {
      std::swap(g[0], g[1]);
      std::swap(arm[0], arm[1]);
    }
    if (arm[0] < 0) continue;  // the object on the floor, or nothing of an arm
    PoseCollision hit{arm[0], arm[1], geomName(m, g[0]), geomName(m, g[1]), -contact.dist};
    if (arm[1] >= 0) {  // two arms, or one arm with itself (MuJoCo already leaves out parent and child)
      found.push_back(hit);
      continue;
    }
    if (m->geom_bodyid[g[1]] == 0 && geomName(m, g[1]) != "ground") {  // a support that collides with arms
      hit.support = true;
      found.push_back(hit);
      continue;
    }
    if (object[0] || object[1]) {  // an arm on the object: only its hand (its pads) may touch it
      int body = m->geom_bodyid[g[0]];
      while (body > 0 && body != model.arms[arm[0]].ee_body) body = m->body_parentid[body];
      if (body <= 0) found.push_back(hit);
    }
  }
  return found;
}

std::vector<double> handOverlaps(const WorldModel& model, const WorldData& data) {
  const mjModel* m = data.stick_model ? data.stick_model.get() : model.mj.get();
  const mjData* d = data.mj.get();
  std::vector<double> deepest(model.arms.size(), 0.0);
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& contact = d->contact[c];
    for (const auto& [hand, other] : {std::pair{contact.geom1, contact.geom2}, std::pair{contact.geom2, contact.geom1}}) {
      if (m->geom_bodyid[other] != model.object_body) continue;
      const int arm = armOfBody(model, m->geom_bodyid[hand]);
      if (arm >= 0) deepest[arm] = std::max(deepest[arm], -contact.dist);
    }
  }
  return deepest;
}

}  // namespace coopmanip::sim
