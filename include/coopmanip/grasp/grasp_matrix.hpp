#pragma once

// The grasp description matrix G of the virtual linkage model and its closed-form inverse.
//
//   [F_r; M_r; t; tau] = G [f; m]        G = [ W_f  W_m ; Ebar  0 ; 0  Itilde ]   (6N x 6N)
//
// f = [f_1..f_N], m = [m_1..m_N]: forces and moments the arms apply to the object at the grasp points, world
// axes. F_r, M_r: their resultant about the reference point O. t: member tensions (positive pulls the grasps
// apart). tau: internal moments. Conventions and formulas: docs/theory.md.
//
// A GraspMatrix fixes the virtual members when it is built; update() moves the grasp points every control
// cycle. The solve and the decomposition never factor the dense G: they cost O(N) and, for a fixed N,
// allocate nothing.

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "coopmanip/grasp/grasp_layout.hpp"

namespace coopmanip::grasp {

/// Geometry more degenerate than this (sine of an angle, normalised volume, relative length) is rejected.
inline constexpr double kDegeneracyTolerance = 1e-9;

template <int N = kDynamic>
class GraspMatrix {
  static_assert(
      N == 2 || N == 3 || N == 4 || N == kDynamic || N == kBounded,
      "GraspMatrix is compiled for N = 2, 3, 4, kBounded (up to 8) and kDynamic; use one of the last two "
      "for other sizes");

 public:
  using Types = GraspTypes<N>;
  using Points = typename Types::Points;
  using Stacked = typename Types::Stacked;
  using Tensions = typename Types::Tensions;
  using InternalMoments = typename Types::InternalMoments;
  using Members = typename Types::Members;
  using Wrench = typename Types::Wrench;

  /// Builds the linkage of a layout: default members where none are given, O at the centroid when not given,
  /// then checks members and geometry.
  /// Throws GraspError naming the grasps at fault.
  explicit GraspMatrix(const GraspLayout<N>& layout);

  /// Moves the grasp points and O, keeping the members (what a controller calls every cycle). For N = 2 the
  /// bending axes become the canonical ones. Throws GraspError on non-finite or degenerate geometry: a member
  /// of zero length, or braces that no longer brace (grasps not joined by a member may coincide here). After
  /// a non-finite or wrongly sized input the old geometry stays in use; after degenerate geometry every query
  /// throws until an update() succeeds.
  void update(const Points& p_W, const Eigen::Vector3d& p_WO);

  /// As update(p_W, p_WO), with the grasp z axes (3 x N, any nonzero length) that set the N = 2 bending axes.
  void update(const Points& p_W, const Eigen::Vector3d& p_WO, const Points& z_W);

  /// The grasp wrenches [f; m] (world, about each grasp point) that produce the resultant F_O = [F_r; M_r]
  /// about O with member tensions t and internal moments tau. Closed form, O(N); throws GraspError on bad
  /// sizes or non-finite input.
  void solve(const Wrench& F_O, const Tensions& t, const InternalMoments& tau, Stacked& f_W,
             Stacked& m_W) const;

  /// The inverse of solve(): resultant about O, tensions t = Ebar f and internal moments tau = Itilde m of
  /// given grasp wrenches (e.g. measured ones). O(N) for the default members.
  void decompose(const Stacked& f_W, const Stacked& m_W, Wrench& F_O, Tensions& t,
                 InternalMoments& tau) const;

  /// [F_r; M_r] = W [f; m].
  Wrench resultant(const Stacked& f_W, const Stacked& m_W) const;

  /// t = Ebar f = (E^T E)^-1 E^T f, the member forces of the linkage that carries f.
  Tensions tensions(const Stacked& f_W) const;

  /// tau = Itilde m.
  InternalMoments internalMoments(const Stacked& m_W) const;

  int graspCount() const { return n_; }
  int memberCount() const { return grasp::memberCount(n_); }
  int internalMomentCount() const { return grasp::internalMomentCount(n_); }

  const Members& members() const { return members_; }         // 0-based pairs, first < second
  const Points& points() const { return p_W_; }               // grasp points, world (m)
  const Eigen::Vector3d& reference() const { return p_WO_; }  // O, world (m)
  const typename Types::MemberDirections& memberDirections() const { return e_W_; }  // unit e_ij, world
  /// N = 2 only: the bending axes actually used (unit, perpendicular to the grasp line), z_i and y_i per
  /// grasp.
  const Points& bendingAxesZ() const { return z_W_; }
  const Points& bendingAxesY() const { return y_W_; }

  // Dense blocks, for analysis, printing and tests (these allocate).
  Eigen::MatrixXd Wf() const;      // 6 x 3N
  Eigen::MatrixXd Wm() const;      // 6 x 3N
  Eigen::MatrixXd W() const;       // 6 x 6N
  Eigen::MatrixXd E() const;       // 3N x members
  Eigen::MatrixXd Ebar() const;    // members x 3N
  Eigen::MatrixXd Itilde() const;  // internal moments x 3N
  Eigen::MatrixXd G() const;       // 6N x 6N

 private:
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  using MemberMatrix =
      Eigen::Matrix<double, Types::kMembers, Types::kMembers, 0, Types::kMaxMembers, Types::kMaxMembers>;
  using Braces =
      Eigen::Matrix<int, 3, Types::kN, 0, 3, Types::kMaxN>;  // per grasp j: its members to earlier ones

  void validateMembers();
  void updateGeometry(const Points& p_W, const Eigen::Vector3d& p_WO, const Points* z_W);
  void checkBraces() const;
  void factorGeneralTruss();
  void peelTensions(Stacked& residual, Tensions& t) const;
  Wrench applyWf(const Stacked& f_W) const;                                // W_f f = [sum f_i; sum r_i x f_i]
  void addWfTranspose(const Wrench& y, double scale, Stacked& f_W) const;  // f += scale W_f^T y
  void checkFinite(const Points& p, const char* what) const;
  void checkValid() const;

  int n_;
  Members members_;
  bool valid_ = false;      // the geometry passed every check
  bool henneberg_ = false;  // members in the order "each grasp braced by min(j, 3) earlier grasps"
  Braces braces_;

  Points p_W_;                            // grasp points (m)
  Eigen::Vector3d p_WO_;                  // reference point (m)
  Points r_W_;                            // p_i - O (m)
  typename Types::MemberDirections e_W_;  // unit member directions e_ij = (p_j - p_i)/|p_j - p_i|
  Points z_W_, y_W_;                      // N = 2 bending axes (unit, perpendicular to e)
  Eigen::LLT<Matrix6> WfWfT_;             // W_f W_f^T, N >= 3
  Eigen::LDLT<MemberMatrix> EtE_;         // E^T E, for member lists that are not Henneberg-ordered
};

// Instantiated in the library for these sizes; other fixed sizes can use kDynamic.
extern template class GraspMatrix<2>;
extern template class GraspMatrix<3>;
extern template class GraspMatrix<4>;
extern template class GraspMatrix<kDynamic>;
extern template class GraspMatrix<kBounded>;

}  // namespace coopmanip::grasp
