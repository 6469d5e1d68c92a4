#include "coopmanip/sim/cell.hpp"

namespace coopmanip::sim {

std::string_view objectShapeName(ObjectShape shape) {
  return shape == ObjectShape::kCylinder ? "cylinder" : "box";
}

bool parseObjectShape(std::string_view name, ObjectShape& shape) {
  if (name == "box")
    shape = ObjectShape::kBox;
  else if (name == "cylinder")
    shape = ObjectShape::kCylinder;
  else
    return false;
  return true;
}

Eigen::Vector3d objectInertia(const CellObject& object) {
  if (object.inertia) return *object.inertia;
  const double m = object.mass;
  const Eigen::Vector3d s2 = object.size.cwiseAbs2();
  if (object.shape == ObjectShape::kBox)  // solid box of full extents a, b, c: m (b^2 + c^2) / 12, ...
    return m / 12.0 * Eigen::Vector3d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y());
  // Solid cylinder of radius r and length l along z: m (3 r^2 + l^2) / 12 about x and y, m r^2 / 2 about z.
  const double r2 = s2.x() / 4.0, l2 = s2.z();
  return Eigen::Vector3d(m * (3.0 * r2 + l2) / 12.0, m * (3.0 * r2 + l2) / 12.0, m * r2 / 2.0);
}

}  // namespace coopmanip::sim
