#include "grasp/truss_diagnosis.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <string>

#include "coopmanip/grasp/grasp_error.hpp"
#include "coopmanip/grasp/grasp_matrix.hpp"

namespace coopmanip::grasp::detail {

namespace {

std::vector<int> oneBased(std::vector<int> grasps) {
  std::sort(grasps.begin(), grasps.end());
  grasps.erase(std::unique(grasps.begin(), grasps.end()), grasps.end());
  for (int& g : grasps) ++g;
  return grasps;
}

double layoutSize(const Eigen::Matrix3Xd& p_W) {
  const Eigen::Vector3d c = p_W.rowwise().mean();
  return (p_W.colwise() - c).colwise().norm().maxCoeff();
}

// Sine of the angle at a between b and c.
double collinearity(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return (b - a).normalized().cross((c - a).normalized()).norm();
}

// |det| of the unit edge directions from a to b, c, d: 0 when the four points are coplanar.
double coplanarity(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                   const Eigen::Vector3d& d) {
  Eigen::Matrix3d D;
  D << (b - a).normalized(), (c - a).normalized(), (d - a).normalized();
  return std::abs(D.determinant());
}

[[noreturn]] void throwCoplanar(std::vector<int> grasps, const std::string& why) {
  auto g = oneBased(std::move(grasps));
  throw GraspError("grasps " + listGrasps(g) + " are coplanar" + why, g);
}

}  // namespace

void throwCoincident(int i, int j) {
  auto g = oneBased({i, j});
  throw GraspError("grasps " + listGrasps(g) + " coincide: a virtual member needs two distinct points", g);
}

void throwCollinear(std::vector<int> grasps) {
  auto g = oneBased(std::move(grasps));
  throw GraspError("grasps " + listGrasps(g) + " are collinear: the virtual linkage cannot brace them", g);
}

void checkDistinct(const Eigen::Matrix3Xd& p_W) {
  const double scale = layoutSize(p_W);
  for (Eigen::Index i = 0; i < p_W.cols(); ++i)
    for (Eigen::Index j = i + 1; j < p_W.cols(); ++j)
      if ((p_W.col(j) - p_W.col(i)).norm() <= kDegeneracyTolerance * scale || scale == 0.0)
        throwCoincident(static_cast<int>(i), static_cast<int>(j));
}

void throwBadBraces(const Eigen::Matrix3Xd& p_W, int j, const std::vector<int>& braced_by) {
  for (std::size_t a = 0; a < braced_by.size(); ++a)
    for (std::size_t b = a + 1; b < braced_by.size(); ++b)
      if (collinearity(p_W.col(j), p_W.col(braced_by[a]), p_W.col(braced_by[b])) < 1e3 * kDegeneracyTolerance)
        throwCollinear({j, braced_by[a], braced_by[b]});
  std::vector<int> all = braced_by;
  all.push_back(j);
  throwCoplanar(all, ": the virtual linkage cannot brace them");
}

void throwFlexibleTruss(const Eigen::Matrix3Xd& p_W, const Eigen::Matrix2Xi& members) {
  const Eigen::Index n = p_W.cols(), m = members.cols();
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(3 * n, m);
  for (Eigen::Index k = 0; k < m; ++k) {
    const int i = members(0, k), j = members(1, k);
    const Eigen::Vector3d e = (p_W.col(j) - p_W.col(i)).normalized();
    E.block<3, 1>(3 * i, k) = -e;
    E.block<3, 1>(3 * j, k) = e;
  }
  // A self-stress: member forces t != 0 with E t = 0. JacobiSVD sorts singular values in decreasing order.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(E, Eigen::ComputeFullV);
  const Eigen::VectorXd stress = svd.matrixV().col(m - 1);
  const double peak = stress.cwiseAbs().maxCoeff();
  std::vector<int> grasps;
  std::string pairs;
  for (Eigen::Index k = 0; k < m; ++k) {
    if (std::abs(stress(k)) <= 1e-6 * peak) continue;
    grasps.push_back(members(0, k));
    grasps.push_back(members(1, k));
    pairs += (pairs.empty() ? "" : ", ") + std::string("(") + std::to_string(members(0, k) + 1) + "," +
             std::to_string(members(1, k) + 1) + ")";
  }
  std::sort(grasps.begin(), grasps.end());
  grasps.erase(std::unique(grasps.begin(), grasps.end()), grasps.end());
  if (grasps.size() == 3 &&
      collinearity(p_W.col(grasps[0]), p_W.col(grasps[1]), p_W.col(grasps[2])) < 1e3 * kDegeneracyTolerance)
    throwCollinear(grasps);
  if (grasps.size() == 4 && coplanarity(p_W.col(grasps[0]), p_W.col(grasps[1]), p_W.col(grasps[2]),
                                        p_W.col(grasps[3])) < 1e3 * kDegeneracyTolerance)
    throwCoplanar(grasps, ": the virtual linkage cannot brace them");
  auto g = oneBased(grasps);
  throw GraspError("the virtual members leave the linkage flexible: members " + pairs + " among grasps " +
                       listGrasps(g) + " are in a self-stress, so some grasp is not braced in three directions",
                   g);
}

}  // namespace coopmanip::grasp::detail
