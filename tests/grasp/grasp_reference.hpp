#pragma once

// The independent twin of the grasp library: G assembled from theory.md's definitions in the most
// literal dense way, with Ebar as an SVD pseudo-inverse of E. Nothing here calls the library's solve path.

#include <Eigen/Dense>
#include <random>
#include <utility>
#include <vector>

namespace coopmanip::test {

inline Eigen::Matrix3d hat(const Eigen::Vector3d& r) {
  Eigen::Matrix3d S;
  S << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return S;
}

struct ReferenceGrasp {
  Eigen::MatrixXd Wf, Wm, E, Ebar, Itilde, G;
};

/// G of points p (3 x N) about O with members (0-based pairs) and, for N = 2, grasp z axes z (3 x 2).
inline ReferenceGrasp referenceGrasp(const Eigen::Matrix3Xd& p, const Eigen::Vector3d& O,
                                     const std::vector<std::pair<int, int>>& members,
                                     const Eigen::Matrix3Xd& z = Eigen::Matrix3Xd()) {
  const int n = static_cast<int>(p.cols());
  const int m = static_cast<int>(members.size());
  ReferenceGrasp g;
  g.Wf = Eigen::MatrixXd::Zero(6, 3 * n);
  g.Wm = Eigen::MatrixXd::Zero(6, 3 * n);
  for (int i = 0; i < n; ++i) {
    g.Wf.block(0, 3 * i, 3, 3) = Eigen::Matrix3d::Identity();
    g.Wf.block(3, 3 * i, 3, 3) = hat(p.col(i) - O);
    g.Wm.block(3, 3 * i, 3, 3) = Eigen::Matrix3d::Identity();
  }
  g.E = Eigen::MatrixXd::Zero(3 * n, m);
  for (int k = 0; k < m; ++k) {
    const auto [i, j] = members[k];
    const Eigen::Vector3d e = (p.col(j) - p.col(i)) / (p.col(j) - p.col(i)).norm();
    g.E.block(3 * i, k, 3, 1) = -e;
    g.E.block(3 * j, k, 3, 1) = e;
  }
  g.Ebar = g.E.completeOrthogonalDecomposition().pseudoInverse();
  if (n == 2) {
    const Eigen::Vector3d e = (p.col(1) - p.col(0)).normalized();
    g.Itilde = Eigen::MatrixXd::Zero(5, 6);
    Eigen::Vector3d zp[2], y[2];
    for (int i = 0; i < 2; ++i) {
      zp[i] = (z.col(i) - z.col(i).dot(e) * e).normalized();
      y[i] = zp[i].cross(i == 0 ? e : Eigen::Vector3d(-e));
    }
    g.Itilde.block(0, 0, 1, 3) = e.transpose();
    g.Itilde.block(0, 3, 1, 3) = -e.transpose();
    g.Itilde.block(1, 0, 1, 3) = y[0].transpose();
    g.Itilde.block(2, 0, 1, 3) = zp[0].transpose();
    g.Itilde.block(3, 3, 1, 3) = y[1].transpose();
    g.Itilde.block(4, 3, 1, 3) = zp[1].transpose();
  } else {
    g.Itilde = Eigen::MatrixXd::Identity(3 * n, 3 * n);
  }
  g.G = Eigen::MatrixXd::Zero(6 * n, 6 * n);
  g.G.block(0, 0, 6, 3 * n) = g.Wf;
  g.G.block(0, 3 * n, 6, 3 * n) = g.Wm;
  g.G.block(6, 0, m, 3 * n) = g.Ebar;
  g.G.block(6 + m, 3 * n, g.Itilde.rows(), 3 * n) = g.Itilde;
  return g;
}

/// Uniform numbers in [lo, hi).
inline Eigen::MatrixXd uniform(std::mt19937_64& rng, Eigen::Index rows, Eigen::Index cols, double lo = -1.0,
                               double hi = 1.0) {
  std::uniform_real_distribution<double> u(lo, hi);
  Eigen::MatrixXd M(rows, cols);
  for (Eigen::Index i = 0; i < M.size(); ++i) M(i) = u(rng);
  return M;
}

/// Largest relative deviation of a from b, relative to max(1, |b|).
inline double relativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

}  // namespace coopmanip::test
