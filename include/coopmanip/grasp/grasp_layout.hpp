#pragma once

// A multi-grasp layout for the virtual linkage model (docs/theory.md): N grasp points on one object,
// the reference point O about which resultants are taken, optional grasp z axes (used for N = 2) and optional
// explicit virtual members. Sizes are compile-time constants for a fixed N (no heap allocation) or
// Eigen::Dynamic.

#include <Eigen/Core>
#include <cmath>
#include <optional>

namespace coopmanip::grasp {

/// Eigen::Dynamic: the number of grasps is known only at run time (any number; the matrices live on the
/// heap).
inline constexpr int kDynamic = Eigen::Dynamic;

/// Most grasps of a bounded layout.
inline constexpr int kMaxGrasps = 8;

/// The number of grasps is known only at run time and is at most kMaxGrasps: Eigen's bounded sizes keep every
/// matrix inside the object, so a controller for any cell of up to eight arms allocates nothing.
inline constexpr int kBounded = -2;

/// Virtual members of an n-grasp linkage: one for n = 2, 3n - 6 for n >= 3 (a statically determinate truss).
constexpr int memberCount(int n) { return n == kDynamic ? kDynamic : (n == 2 ? 1 : 3 * n - 6); }

/// Internal moments of an n-grasp linkage: 5 for n = 2 (twist and two bendings per grasp), 3n for n >= 3.
constexpr int internalMomentCount(int n) { return n == kDynamic ? kDynamic : (n == 2 ? 5 : 3 * n); }

/// k * n, propagating Eigen::Dynamic.
constexpr int timesGrasps(int k, int n) { return n == kDynamic ? kDynamic : k * n; }

/// The Eigen types of an N-grasp problem (N >= 2, kDynamic or kBounded).
template <int N>
struct GraspTypes {
  static_assert(N == kDynamic || N == kBounded || N >= 2, "a grasp layout has at least two grasps");
  static constexpr int kN = N == kBounded ? kDynamic : N;        // Eigen's column count (Dynamic: run time)
  static constexpr int kMaxN = N == kBounded ? kMaxGrasps : kN;  // Eigen's most columns
  static constexpr int kMembers = memberCount(kN);
  static constexpr int kMaxMembers = memberCount(kMaxN);
  static constexpr int kInternalMoments = internalMomentCount(kN);
  static constexpr int kMaxInternalMoments = N == kBounded ? 3 * kMaxGrasps : kInternalMoments;

  using Points = Eigen::Matrix<double, 3, kN, 0, 3, kMaxN>;  // one column per grasp
  using Stacked =
      Eigen::Matrix<double, timesGrasps(3, kN), 1, 0, timesGrasps(3, kMaxN), 1>;  // [f_1; ...; f_N]
  using Tensions =
      Eigen::Matrix<double, kMembers, 1, 0, kMaxMembers, 1>;  // t, one per member (N, + = tension)
  using InternalMoments = Eigen::Matrix<double, kInternalMoments, 1, 0, kMaxInternalMoments, 1>;  // tau (N m)
  using Members = Eigen::Matrix<int, 2, kMembers, 0, 2, kMaxMembers>;  // member k joins grasps (0,k) < (1,k)
  using MemberDirections =
      Eigen::Matrix<double, 3, kMembers, 0, 3, kMaxMembers>;  // unit e_ij, one per member
  using Wrench = Eigen::Matrix<double, 6, 1>;                 // [force; moment]
};

/// The inputs of a grasp analysis, all in world axes.
template <int N = kDynamic>
struct GraspLayout {
  using Types = GraspTypes<N>;

  typename Types::Points p_W;                      // grasp points (m), one column per grasp
  std::optional<Eigen::Vector3d> p_WO;             // reference point O (m); default: centroid of p_W
  std::optional<typename Types::Points> z_W;       // grasp z axes, any length > 0; used for N = 2 only
  std::optional<typename Types::Members> members;  // explicit virtual members, 0-based; else defaultMembers()
};

/// The centroid of the grasp points, the default reference point.
template <int N>
Eigen::Vector3d centroid(const typename GraspTypes<N>::Points& p_W) {
  return p_W.rowwise().mean();
}

/// The default virtual members (theory.md): (1,2) for N = 2; all pairs for N = 3 and 4; for N >= 5 the
/// tetrahedron on grasps 1-4, then each further grasp tied to three earlier ones, picked nearest first among
/// those that brace it well (non-collinear, non-coplanar with it). Pairs are 0-based, ascending, grouped by
/// their larger grasp. The points must be finite and distinct.
template <int N>
typename GraspTypes<N>::Members defaultMembers(const typename GraspTypes<N>::Points& p_W);

/// A valid layout of n grasps, to build a linkage before the real grasp points are known (a controller gets
/// them with its first measurement): a regular polygon of unit radius, every second grasp raised 0.3 for n
/// > 3.
template <int N>
GraspLayout<N> placeholderLayout(int n) {
  GraspLayout<N> layout;
  layout.p_W.resize(3, n);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * 3.141592653589793 * i / n;
    layout.p_W.col(i) = Eigen::Vector3d(std::cos(a), std::sin(a), n > 3 ? 0.3 * (i % 2) : 0.0);
  }
  return layout;
}

/// The canonical bending axis of a two-grasp layout without grasp frames: the world z axis made perpendicular
/// to the grasp line e (unit), or the world x axis when e is within ~6 degrees of vertical.
Eigen::Vector3d canonicalZAxis(const Eigen::Vector3d& e_unit);

}  // namespace coopmanip::grasp
