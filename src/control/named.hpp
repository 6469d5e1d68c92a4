#pragma once

// What the control sources share privately: reading an enum back from its name, and a pose from a point and
// a quaternion.

#include <Eigen/Geometry>
#include <cstddef>
#include <string_view>

namespace coopmanip::control::detail {

/// The value of `all` whose name (`nameOf`) is `name`, into `out`; false (out untouched) when none is.
template <class E, std::size_t K>
bool parseNamed(std::string_view name, const E (&all)[K], std::string_view (*nameOf)(E), E& out) {
  for (const E e : all)
    if (nameOf(e) == name) {
      out = e;
      return true;
    }
  return false;
}

/// The frame at p with orientation q (normalised).
inline Eigen::Isometry3d pose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.normalized().toRotationMatrix();
  X.translation() = p;
  return X;
}

}  // namespace coopmanip::control::detail
