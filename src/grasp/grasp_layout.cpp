#include "coopmanip/grasp/grasp_layout.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <numeric>
#include <string>
#include <vector>

#include "coopmanip/grasp/grasp_error.hpp"

namespace coopmanip::grasp {

namespace {

// A brace is good enough when its sine (or normalised volume) exceeds this; otherwise the best one is taken
// and update() decides whether the layout is degenerate.
constexpr double kGoodBrace = 0.1;

}  // namespace

template <int N>
typename GraspTypes<N>::Members defaultMembers(const typename GraspTypes<N>::Points& p_W) {
  const int n = static_cast<int>(p_W.cols());
  if (n < 2) throw GraspError("a grasp layout needs at least 2 grasps, got " + std::to_string(n));
  typename GraspTypes<N>::Members members(2, memberCount(n));
  int k = 0;
  auto add = [&](int i, int j) {
    members(0, k) = i;
    members(1, k) = j;
    ++k;
  };

  // Complete graph on the first min(n, 4) grasps, lexicographic: (1,2), (1,3), (1,4), (2,3), ...
  const int base = std::min(n, 4);
  for (int i = 0; i < base; ++i)
    for (int j = i + 1; j < base; ++j) add(i, j);

  // Each further grasp j: three earlier grasps, nearest first, that brace it in three directions.
  std::vector<int> order;
  for (int j = 4; j < n; ++j) {
    order.resize(j);
    std::iota(order.begin(), order.end(), 0);
    const Eigen::Vector3d p_j = p_W.col(j);
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      return (p_W.col(a) - p_j).squaredNorm() < (p_W.col(b) - p_j).squaredNorm();
    });
    auto unit = [&](int i) -> Eigen::Vector3d { return (p_W.col(i) - p_j).normalized(); };

    // Pick from order[from..] the first candidate whose quality exceeds kGoodBrace, else the best one.
    auto pick = [&](std::size_t from, auto quality) {
      int best = order[from];
      double best_q = -1.0;
      for (std::size_t c = from; c < order.size(); ++c) {
        const double q = quality(order[c]);
        if (q > kGoodBrace) return order[c];
        if (q > best_q) best_q = q, best = order[c];
      }
      return best;
    };
    const int a = order[0];
    const Eigen::Vector3d e_a = unit(a);
    const int b = pick(1, [&](int i) { return e_a.cross(unit(i)).norm(); });
    const Eigen::Vector3d e_b = unit(b);
    std::erase(order, b);
    const int c = pick(1, [&](int i) {
      Eigen::Matrix3d D;
      D << e_a, e_b, unit(i);
      return std::abs(D.determinant());
    });
    int braces[3] = {a, b, c};
    std::sort(braces, braces + 3);
    for (int i : braces) add(i, j);
  }
  return members;
}

Eigen::Vector3d canonicalZAxis(const Eigen::Vector3d& e_unit) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d reference = e_unit.cross(z).norm() > 0.1 ? z : Eigen::Vector3d::UnitX();
  return (reference - reference.dot(e_unit) * e_unit).normalized();
}

template GraspTypes<2>::Members defaultMembers<2>(const GraspTypes<2>::Points&);
template GraspTypes<3>::Members defaultMembers<3>(const GraspTypes<3>::Points&);
template GraspTypes<4>::Members defaultMembers<4>(const GraspTypes<4>::Points&);
template GraspTypes<kDynamic>::Members defaultMembers<kDynamic>(const GraspTypes<kDynamic>::Points&);
template GraspTypes<kBounded>::Members defaultMembers<kBounded>(const GraspTypes<kBounded>::Points&);

}  // namespace coopmanip::grasp
