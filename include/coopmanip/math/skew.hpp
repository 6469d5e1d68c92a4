#pragma once

#include <Eigen/Core>

namespace coopmanip {

/// The cross-product matrix of r: skew(r) x = r x x.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& r) {
  Eigen::Matrix3d S;
  S << 0.0, -r.z(), r.y(),  //
      r.z(), 0.0, -r.x(),   //
      -r.y(), r.x(), 0.0;
  return S;
}

}  // namespace coopmanip
