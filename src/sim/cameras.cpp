#include "coopmanip/sim/cameras.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace coopmanip::sim {

namespace {

using Eigen::Vector3d;

constexpr double kDeg = M_PI / 180.0;
constexpr double kAspect = 1.6;  // the views' width over height (the page's 16:10; a 16:9 video shows a little more)

struct Nominal {
  const char* name;
  double azimuth, elevation;  // deg; azimuth from +x toward +y, of the camera as seen from the object
};
constexpr Nominal kNominal[] = {{"front", 0.0, 12.0}, {"three_quarter", 45.0, 30.0}, {"top", 0.0, 70.0}};

bool inObject(const mjModel* m, int body, int object_body) {
  for (; body > 0; body = m->body_parentid[body])
    if (body == object_body) return true;
  return false;
}

// The camera's orientation looking from `pos` at `target`, world z up.
Eigen::Quaterniond lookAt(const Vector3d& pos, const Vector3d& target) {
  const Vector3d z = (pos - target).normalized();
  Vector3d x = Vector3d::UnitZ().cross(z);
  x = x.norm() > 1e-9 ? x.normalized() : Vector3d::UnitY();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return Eigen::Quaterniond(r).normalized();
}

// Points on the object a camera should see: each object geom's centre and, for a box, its corners drawn in to
// 60 % (the rest of the geom types: their centre).
std::vector<Vector3d> objectPoints(const mjModel* m, const mjData* d, int object_body) {
  std::vector<Vector3d> points;
  for (int g = 0; g < m->ngeom; ++g) {
    if (!inObject(m, m->geom_bodyid[g], object_body)) continue;
    const Vector3d x = Eigen::Map<const Vector3d>(d->geom_xpos + 3 * g);
    points.push_back(x);
    if (m->geom_type[g] != mjGEOM_BOX) continue;
    const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> r(d->geom_xmat + 9 * g);
    const Vector3d half = 0.6 * Eigen::Map<const Vector3d>(m->geom_size + 3 * g);
    for (int k = 0; k < 8; ++k)
      points.push_back(x + r * Vector3d((k & 1 ? 1 : -1) * half.x(), (k & 2 ? 1 : -1) * half.y(),
                                        (k & 4 ? 1 : -1) * half.z()));
  }
  return points;
}

}  // namespace

std::vector<CameraView> frameCellCameras(const mjModel* m, const mjData* d, int object_body, int ground_geom) {
  const Vector3d centre = Eigen::Map<const Vector3d>(d->xipos + 3 * object_body);
  std::vector<std::pair<Vector3d, double>> bounds;  // every geom's bounding sphere but the ground's
  for (int g = 0; g < m->ngeom; ++g)
    if (g != ground_geom && m->geom_type[g] != mjGEOM_PLANE && m->geom_group[g] <= 2)
      bounds.emplace_back(Eigen::Map<const Vector3d>(d->geom_xpos + 3 * g), m->geom_rbound[g]);
  const std::vector<Vector3d> targets = objectPoints(m, d, object_body);
  const mjtByte groups[mjNGROUP] = {1, 1, 1, 0, 0, 0};  // what the views draw
  std::vector<CameraView> views;
  for (const Nominal& nominal : kNominal) {
    CameraView view;
    view.name = nominal.name;
    const double tan_v = std::tan(0.5 * view.fovy * kDeg), tan_h = kAspect * tan_v;
    // Every 15 deg of azimuth around the object, nearest the nominal direction first: the one with the least
    // of the object hidden, each step away from the nominal counted as 3 % more of it hidden.
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 24 && best > 0.0; ++k) {
      const int step = (k + 1) / 2 * (k % 2 == 1 ? 1 : -1);
      if (0.03 * std::abs(step) >= best) break;  // farther ones cannot do better
      const double azimuth = (nominal.azimuth + 15.0 * step) * kDeg, elevation = nominal.elevation * kDeg;
      const Vector3d dir(std::cos(azimuth) * std::cos(elevation), std::sin(azimuth) * std::cos(elevation),
                         std::sin(elevation));
      const Eigen::Quaterniond quat = lookAt(centre + dir, centre);
      const Vector3d side = quat * Vector3d::UnitX(), up = quat * Vector3d::UnitY();
      // Near enough that the cell fills the view: each bounding sphere inside both of the frustum's angles,
      // with a margin (the camera looks at the object's centre, so the object stays in the middle).
      double distance = 0.0;
      for (const auto& [x, r] : bounds) {
        const Vector3d v = x - centre;
        distance = std::max({distance, v.dot(dir) + (std::abs(v.dot(side)) + r) / tan_h,
                             v.dot(dir) + (std::abs(v.dot(up)) + r) / tan_v});
      }
      distance = std::max(0.6, 1.05 * distance);
      const Vector3d pos = centre + distance * dir;
      // A target point is hidden when the first geom a ray from the camera toward it meets is not the object's.
      int hidden = 0;
      for (const Vector3d& target : targets) {
        const Vector3d ray = target - pos;
        int hit = -1;
        mj_ray(m, d, pos.data(), ray.data(), groups, 1, -1, &hit);
        if (hit < 0 || !inObject(m, m->geom_bodyid[hit], object_body)) ++hidden;
      }
      const double score = static_cast<double>(hidden) / static_cast<double>(targets.size()) + 0.03 * std::abs(step);
      if (score < best) {
        best = score;
        view.pos = pos;
        view.quat = quat;
      }
    }
    views.push_back(view);
  }
  return views;
}

void applyCameras(mjModel* m, const std::vector<CameraView>& views) {
  for (const CameraView& view : views) {
    const int c = mj_name2id(m, mjOBJ_CAMERA, view.name.c_str());
    if (c < 0 || m->cam_bodyid[c] != 0) continue;
    for (int k = 0; k < 3; ++k) m->cam_pos[3 * c + k] = view.pos[k];
    const mjtNum q[4] = {view.quat.w(), view.quat.x(), view.quat.y(), view.quat.z()};
    for (int k = 0; k < 4; ++k) m->cam_quat[4 * c + k] = q[k];
    m->cam_fovy[c] = view.fovy;
    m->cam_mode[c] = mjCAMLIGHT_FIXED;
  }
}

std::vector<CameraView> cellCameras(const mjModel* m) {
  std::vector<CameraView> views;
  for (const char* name : kCellCameras) {
    const int c = mj_name2id(m, mjOBJ_CAMERA, name);
    if (c < 0) continue;
    CameraView view;
    view.name = name;
    view.pos = Vector3d(m->cam_pos[3 * c], m->cam_pos[3 * c + 1], m->cam_pos[3 * c + 2]);
    view.quat = Eigen::Quaterniond(m->cam_quat[4 * c], m->cam_quat[4 * c + 1], m->cam_quat[4 * c + 2],
                                   m->cam_quat[4 * c + 3]);
    view.fovy = m->cam_fovy[c];
    views.push_back(view);
  }
  return views;
}

}  // namespace coopmanip::sim
