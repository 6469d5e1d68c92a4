#include "coopmanip/grasp/grasp_matrix.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "coopmanip/grasp/grasp_error.hpp"
#include "coopmanip/math/skew.hpp"
#include "grasp/truss_diagnosis.hpp"

namespace coopmanip::grasp {

namespace {

std::string str(Eigen::Index v) { return std::to_string(v); }

template <typename Derived>
void checkSize(const Eigen::MatrixBase<Derived>& v, Eigen::Index expected, const char* what) {
  if (v.size() != expected)
    throw GraspError(std::string(what) + ": expected " + str(expected) + " values, got " + str(v.size()));
}

// A vector of n entries, for fixed sizes too (where V(n) could mean "one coefficient equal to n").
template <typename V>
V sized(Eigen::Index n) {
  V v;
  v.resize(n);
  return v;
}

template <typename Derived>
void checkFiniteVector(const Eigen::MatrixBase<Derived>& v, const char* what) {
  if (!v.allFinite()) throw GraspError(std::string(what) + ": not finite");
}

}  // namespace

template <int N>
GraspMatrix<N>::GraspMatrix(const GraspLayout<N>& layout) : n_(static_cast<int>(layout.p_W.cols())) {
  if (n_ < 2) throw GraspError("a grasp layout needs at least 2 grasps, got " + str(n_));
  checkFinite(layout.p_W, "position");  // before the distance checks; updateGeometry() checks the rest
  detail::checkDistinct(layout.p_W);

  members_ = layout.members ? *layout.members : defaultMembers<N>(layout.p_W);
  validateMembers();
  // Factors a layout may never use (N = 2 needs neither) still get a status: an Eigen decomposition before
  // compute() holds an indeterminate one, which copying the matrix would read.
  WfWfT_.compute(Matrix6::Identity());
  EtE_.compute(MemberMatrix::Identity(memberCount(), memberCount()));

  p_W_.resize(3, n_);
  r_W_.resize(3, n_);
  z_W_.setZero(3, n_);
  y_W_.setZero(3, n_);
  e_W_.resize(3, memberCount());
  // Eigen decompositions leave their status unset until compute(): copying one before that reads it
  // uninitialised (UBSan). Not every layout computes both, so start both from the identity.
  WfWfT_.compute(Matrix6::Identity());
  EtE_.compute(MemberMatrix::Identity(memberCount(), memberCount()));
  updateGeometry(layout.p_W, layout.p_WO.value_or(centroid<N>(layout.p_W)), layout.z_W ? &*layout.z_W : nullptr);
}

template <int N>
void GraspMatrix<N>::validateMembers() {
  const Eigen::Index expected = memberCount();
  if (members_.cols() != expected)
    throw GraspError("members: expected " + str(expected) + " pairs for " + str(n_) + " grasps" +
                     (n_ == 2 ? "" : " (3N - 6)") + ", got " + str(members_.cols()));
  std::vector<std::pair<int, int>> seen;
  std::vector<int> degree(n_, 0);
  for (Eigen::Index k = 0; k < expected; ++k) {
    int i = members_(0, k), j = members_(1, k);
    for (int g : {i, j})
      if (g < 0 || g >= n_)
        throw GraspError("members: pair " + str(k + 1) + " names grasp " + str(g + 1) + ", but there are " +
                         str(n_) + " grasps");
    if (i == j) throw GraspError("members: pair " + str(k + 1) + " joins grasp " + str(i + 1) + " to itself", {i + 1});
    if (i > j) std::swap(i, j);
    members_(0, k) = i;
    members_(1, k) = j;
    seen.emplace_back(i, j);
    ++degree[i];
    ++degree[j];
  }
  std::sort(seen.begin(), seen.end());
  if (auto dup = std::adjacent_find(seen.begin(), seen.end()); dup != seen.end())
    throw GraspError("members: grasps " + str(dup->first + 1) + " and " + str(dup->second + 1) + " are joined twice",
                     {dup->first + 1, dup->second + 1});
  const int needed = n_ == 2 ? 1 : (n_ == 3 ? 2 : 3);
  for (int g = 0; g < n_; ++g)
    if (degree[g] < needed)
      throw GraspError("members: grasp " + str(g + 1) + " has " + str(degree[g]) + " member" +
                           (degree[g] == 1 ? "" : "s") + "; a rigid linkage of " + str(n_) +
                           " grasps needs at least " + str(needed) + " at every grasp",
                       {g + 1});

  // Henneberg order: grasp j (0-based) is braced by exactly min(j, 3) members to earlier grasps. The default
  // members are built so; such a truss is rigid iff every brace is non-degenerate, and its tensions peel off
  // grasp by grasp in O(N).
  braces_.setConstant(3, n_, -1);
  std::vector<int> earlier(n_, 0);
  henneberg_ = true;
  for (Eigen::Index k = 0; k < expected; ++k) {
    const int j = members_(1, k);
    if (earlier[j] == 3) {
      henneberg_ = false;
      break;
    }
    braces_(earlier[j]++, j) = static_cast<int>(k);
  }
  for (int j = 1; j < n_ && henneberg_; ++j) henneberg_ = earlier[j] == std::min(j, 3);
}

template <int N>
void GraspMatrix<N>::checkFinite(const Points& p, const char* what) const {
  for (Eigen::Index i = 0; i < p.cols(); ++i)
    if (!p.col(i).allFinite())
      throw GraspError("grasp " + str(i + 1) + ": " + what + " is not finite", {static_cast<int>(i) + 1});
}

template <int N>
void GraspMatrix<N>::update(const Points& p_W, const Eigen::Vector3d& p_WO) {
  updateGeometry(p_W, p_WO, nullptr);
}

template <int N>
void GraspMatrix<N>::update(const Points& p_W, const Eigen::Vector3d& p_WO, const Points& z_W) {
  updateGeometry(p_W, p_WO, &z_W);
}

template <int N>
void GraspMatrix<N>::updateGeometry(const Points& p_W, const Eigen::Vector3d& p_WO, const Points* z_W) {
  if (p_W.cols() != n_) throw GraspError("expected " + str(n_) + " grasp points, got " + str(p_W.cols()));
  if (z_W && z_W->cols() != n_) throw GraspError("expected " + str(n_) + " z axes, got " + str(z_W->cols()));
  checkFinite(p_W, "position");
  if (z_W) checkFinite(*z_W, "z_axis");
  if (!p_WO.allFinite()) throw GraspError("the reference point is not finite");

  // From here on the state changes; it is usable again only if the new geometry passes every check.
  valid_ = false;
  p_W_ = p_W;
  p_WO_ = p_WO;
  r_W_ = p_W.colwise() - p_WO;

  // Member directions; a member shorter than the tolerance of the layout's size joins coincident grasps.
  double scale = 0.0;
  for (Eigen::Index k = 0; k < members_.cols(); ++k)
    scale = std::max(scale, (p_W.col(members_(1, k)) - p_W.col(members_(0, k))).norm());
  for (Eigen::Index k = 0; k < members_.cols(); ++k) {
    const Eigen::Vector3d d = p_W.col(members_(1, k)) - p_W.col(members_(0, k));
    const double length = d.norm();
    if (!(length > kDegeneracyTolerance * scale)) detail::throwCoincident(members_(0, k), members_(1, k));
    e_W_.col(k) = d / length;
  }

  if (n_ == 2) {
    // Bending axes: z_i made perpendicular to the grasp line (theory.md's z_i when it already is), y_i = z_i x e
    // for grasp 1 and z_2 x (-e) for grasp 2.
    const Eigen::Vector3d e = e_W_.col(0);
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector3d z = z_W ? Eigen::Vector3d(z_W->col(i)) : canonicalZAxis(e);
      const Eigen::Vector3d z_perp = z - z.dot(e) * e;
      if (!(z_perp.norm() > kDegeneracyTolerance * z.norm()))
        throw GraspError("grasp " + str(i + 1) + ": z_axis is " + (z.norm() == 0.0 ? "zero" : "along the grasp line") +
                             "; the bending axes need a z axis off the line between the grasps",
                         {i + 1});
      z_W_.col(i) = z_perp.normalized();
      y_W_.col(i) = z_W_.col(i).cross(i == 0 ? e : Eigen::Vector3d(-e));
    }
    valid_ = true;
    return;
  }

  if (henneberg_)
    checkBraces();
  else
    factorGeneralTruss();

  // W_f W_f^T = [n I, -skew(s); skew(s), S], s = sum r_i, S = sum (|r_i|^2 I - r_i r_i^T).
  const Eigen::Vector3d s = r_W_.rowwise().sum();
  const Eigen::Matrix3d S =
      r_W_.colwise().squaredNorm().sum() * Eigen::Matrix3d::Identity() - r_W_ * r_W_.transpose();
  Matrix6 A;
  A << n_ * Eigen::Matrix3d::Identity(), -skew(s), skew(s), S;
  WfWfT_.compute(A);
  if (WfWfT_.info() != Eigen::Success) {
    std::vector<int> all(n_);
    for (int i = 0; i < n_; ++i) all[i] = i;
    detail::throwCollinear(all);
  }
  valid_ = true;
}

template <int N>
void GraspMatrix<N>::checkValid() const {
  if (!valid_)
    throw GraspError("the grasp geometry was rejected by the last update(); update it with valid geometry first");
}

template <int N>
void GraspMatrix<N>::checkBraces() const {
  for (int j = 2; j < n_; ++j) {
    const int c = std::min(j, 3);
    double quality;
    if (c == 2) {
      quality = e_W_.col(braces_(0, j)).cross(e_W_.col(braces_(1, j))).norm();
    } else {
      Eigen::Matrix3d D;
      D << e_W_.col(braces_(0, j)), e_W_.col(braces_(1, j)), e_W_.col(braces_(2, j));
      quality = std::abs(D.determinant());
    }
    if (!(quality > kDegeneracyTolerance)) {
      std::vector<int> by;
      for (int b = 0; b < c; ++b) by.push_back(members_(0, braces_(b, j)));
      detail::throwBadBraces(p_W_, j, by);
    }
  }
}

template <int N>
void GraspMatrix<N>::factorGeneralTruss() {
  // (E^T E)_ab = sum over the grasps members a and b share of (+-e_a).(+-e_b); the diagonal is 2.
  const Eigen::Index m = members_.cols();
  MemberMatrix EtE;
  EtE.resize(m, m);
  for (Eigen::Index a = 0; a < m; ++a)
    for (Eigen::Index b = 0; b < m; ++b) {
      double v = 0.0;
      for (int ea = 0; ea < 2; ++ea)
        for (int eb = 0; eb < 2; ++eb)
          if (members_(ea, a) == members_(eb, b)) v += (ea == eb ? 1.0 : -1.0) * e_W_.col(a).dot(e_W_.col(b));
      EtE(a, b) = v;
    }
  EtE_.compute(EtE);
  const auto D = EtE_.vectorD();
  if (EtE_.info() != Eigen::Success || !(D.minCoeff() > kDegeneracyTolerance * 2.0))
    detail::throwFlexibleTruss(p_W_, members_);
}

template <int N>
void GraspMatrix<N>::solve(const Wrench& F_O, const Tensions& t, const InternalMoments& tau, Stacked& f_W,
                           Stacked& m_W) const {
  checkValid();
  checkSize(t, memberCount(), "tensions");
  checkSize(tau, internalMomentCount(), "internal moments");
  checkFiniteVector(F_O, "resultant");
  checkFiniteVector(t, "tensions");
  checkFiniteVector(tau, "internal moments");
  f_W.resize(3 * n_);
  m_W.resize(3 * n_);

  if (n_ == 2) {
    // f_1 = F/2 - d, f_2 = F/2 + d; the moment balance about O fixes d across e, the tension fixes it along e.
    const Eigen::Vector3d e = e_W_.col(0);
    const double length = (p_W_.col(1) - p_W_.col(0)).norm();
    const Eigen::Vector3d c = 0.5 * (r_W_.col(0) + r_W_.col(1));
    const Eigen::Vector3d F = F_O.template head<3>();
    const Eigen::Vector3d M = F_O.template tail<3>() - c.cross(F);  // moment left for d and the grasp moments
    const double twist_sum = e.dot(M);
    const Eigen::Vector3d m1 = 0.5 * (twist_sum + tau(0)) * e + tau(1) * y_W_.col(0) + tau(2) * z_W_.col(0);
    const Eigen::Vector3d m2 = 0.5 * (twist_sum - tau(0)) * e + tau(3) * y_W_.col(1) + tau(4) * z_W_.col(1);
    const Eigen::Vector3d w = M - m1 - m2;  // = length e x d, perpendicular to e
    const Eigen::Vector3d d = t(0) * e + w.cross(e) / length;
    f_W.template segment<3>(0) = 0.5 * F - d;
    f_W.template segment<3>(3) = 0.5 * F + d;
    m_W.template segment<3>(0) = m1;
    m_W.template segment<3>(3) = m2;
    return;
  }

  // m = tau; f = W_f^T (W_f W_f^T)^-1 ([F_r; M_r] - W_m m) + E t.
  if constexpr (N != 2) m_W = tau;
  Wrench rhs = F_O;
  for (int i = 0; i < n_; ++i) rhs.template tail<3>() -= m_W.template segment<3>(3 * i);
  f_W.setZero();
  addWfTranspose(WfWfT_.solve(rhs), 1.0, f_W);
  for (Eigen::Index k = 0; k < members_.cols(); ++k) {
    f_W.template segment<3>(3 * members_(0, k)) -= t(k) * e_W_.col(k);
    f_W.template segment<3>(3 * members_(1, k)) += t(k) * e_W_.col(k);
  }
}

template <int N>
typename GraspMatrix<N>::Wrench GraspMatrix<N>::applyWf(const Stacked& f_W) const {
  Wrench F = Wrench::Zero();
  for (int i = 0; i < n_; ++i) {
    F.template head<3>() += f_W.template segment<3>(3 * i);
    F.template tail<3>() += r_W_.col(i).cross(f_W.template segment<3>(3 * i));
  }
  return F;
}

template <int N>
void GraspMatrix<N>::addWfTranspose(const Wrench& y, double scale, Stacked& f_W) const {
  for (int i = 0; i < n_; ++i)
    f_W.template segment<3>(3 * i) += scale * (y.template head<3>() + y.template tail<3>().cross(r_W_.col(i)));
}

template <int N>
typename GraspMatrix<N>::Wrench GraspMatrix<N>::resultant(const Stacked& f_W, const Stacked& m_W) const {
  checkValid();
  checkSize(f_W, 3 * n_, "grasp forces");
  checkSize(m_W, 3 * n_, "grasp moments");
  Wrench F = applyWf(f_W);
  for (int i = 0; i < n_; ++i) F.template tail<3>() += m_W.template segment<3>(3 * i);
  return F;
}

template <int N>
typename GraspMatrix<N>::Tensions GraspMatrix<N>::tensions(const Stacked& f_W) const {
  checkValid();
  checkSize(f_W, 3 * n_, "grasp forces");
  auto t = sized<Tensions>(memberCount());
  if (n_ == 2) {
    t(0) = 0.5 * e_W_.col(0).dot(f_W.template segment<3>(3) - f_W.template segment<3>(0));
    return t;
  }
  if (!henneberg_) {
    auto Etf = sized<Tensions>(memberCount());
    for (Eigen::Index k = 0; k < members_.cols(); ++k)
      Etf(k) = e_W_.col(k).dot(f_W.template segment<3>(3 * members_(1, k)) -
                               f_W.template segment<3>(3 * members_(0, k)));
    t = EtE_.solve(Etf);
    return t;
  }
  // Ebar f = Ebar f_eq, f_eq the self-equilibrated part of f (range(E) = null(W_f) for a rigid linkage): remove
  // W_f^T (W_f W_f^T)^-1 W_f f, then solve E t = f_eq exactly, grasp by grasp from the last.
  Stacked residual = f_W;
  addWfTranspose(WfWfT_.solve(applyWf(f_W)), -1.0, residual);
  peelTensions(residual, t);
  return t;
}

template <int N>
void GraspMatrix<N>::peelTensions(Stacked& residual, Tensions& t) const {
  for (int j = n_ - 1; j >= 1; --j) {
    const int c = std::min(j, 3);
    const Eigen::Vector3d r_j = residual.template segment<3>(3 * j);
    Eigen::Vector3d t_j = Eigen::Vector3d::Zero();
    if (c == 1) {
      t_j(0) = e_W_.col(braces_(0, j)).dot(r_j);
    } else if (c == 2) {
      Eigen::Matrix<double, 3, 2> A;
      A << e_W_.col(braces_(0, j)), e_W_.col(braces_(1, j));
      t_j.template head<2>() = (A.transpose() * A).inverse() * (A.transpose() * r_j);
    } else {
      Eigen::Matrix3d A;
      A << e_W_.col(braces_(0, j)), e_W_.col(braces_(1, j)), e_W_.col(braces_(2, j));
      t_j = A.inverse() * r_j;
    }
    for (int b = 0; b < c; ++b) {
      const int k = braces_(b, j);
      t(k) = t_j(b);
      residual.template segment<3>(3 * members_(0, k)) += t_j(b) * e_W_.col(k);
      residual.template segment<3>(3 * j) -= t_j(b) * e_W_.col(k);
    }
  }
}

template <int N>
typename GraspMatrix<N>::InternalMoments GraspMatrix<N>::internalMoments(const Stacked& m_W) const {
  checkValid();
  checkSize(m_W, 3 * n_, "grasp moments");
  auto tau = sized<InternalMoments>(internalMomentCount());
  if (n_ == 2) {
    const Eigen::Vector3d m1 = m_W.template segment<3>(0), m2 = m_W.template segment<3>(3);
    tau << e_W_.col(0).dot(m1 - m2), y_W_.col(0).dot(m1), z_W_.col(0).dot(m1), y_W_.col(1).dot(m2),
        z_W_.col(1).dot(m2);
  } else if constexpr (N != 2) {
    tau = m_W;
  }
  return tau;
}

template <int N>
void GraspMatrix<N>::decompose(const Stacked& f_W, const Stacked& m_W, Wrench& F_O, Tensions& t,
                               InternalMoments& tau) const {
  F_O = resultant(f_W, m_W);
  t = tensions(f_W);
  tau = internalMoments(m_W);
}

// ---- Dense blocks -----------------------------------------------------------------------------------------------

template <int N>
Eigen::MatrixXd GraspMatrix<N>::Wf() const {
  checkValid();
  Eigen::MatrixXd Wf = Eigen::MatrixXd::Zero(6, 3 * n_);
  for (int i = 0; i < n_; ++i) {
    Wf.block<3, 3>(0, 3 * i).setIdentity();
    Wf.block<3, 3>(3, 3 * i) = skew(r_W_.col(i));
  }
  return Wf;
}

template <int N>
Eigen::MatrixXd GraspMatrix<N>::Wm() const {
  checkValid();
  Eigen::MatrixXd Wm = Eigen::MatrixXd::Zero(6, 3 * n_);
  for (int i = 0; i < n_; ++i) Wm.block<3, 3>(3, 3 * i).setIdentity();
  return Wm;
}

template <int N>
Eigen::MatrixXd GraspMatrix<N>::W() const {
  Eigen::MatrixXd W(6, 6 * n_);
  W << Wf(), Wm();
  return W;
}

template <int N>
Eigen::MatrixXd GraspMatrix<N>::E() const {
  checkValid();
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(3 * n_, memberCount());
  for (Eigen::Index k = 0; k < members_.cols(); ++k) {
    E.block<3, 1>(3 * members_(0, k), k) = -e_W_.col(k);
    E.block<3, 1>(3 * members_(1, k), k) = e_W_.col(k);
  }
  return E;
}

template <int N>
Eigen::MatrixXd GraspMatrix<N>::Ebar() const {
  const Eigen::MatrixXd E = this->E();
  return (E.transpose() * E).ldlt().solve(E.transpose());
}

template <int N>
Eigen::MatrixXd GraspMatrix<N>::Itilde() const {
  checkValid();
  if (n_ != 2) return Eigen::MatrixXd::Identity(3 * n_, 3 * n_);
  Eigen::MatrixXd I = Eigen::MatrixXd::Zero(5, 6);
  I.block<1, 3>(0, 0) = e_W_.col(0).transpose();
  I.block<1, 3>(0, 3) = -e_W_.col(0).transpose();
  I.block<1, 3>(1, 0) = y_W_.col(0).transpose();
  I.block<1, 3>(2, 0) = z_W_.col(0).transpose();
  I.block<1, 3>(3, 3) = y_W_.col(1).transpose();
  I.block<1, 3>(4, 3) = z_W_.col(1).transpose();
  return I;
}

template <int N>
Eigen::MatrixXd GraspMatrix<N>::G() const {
  const int n3 = 3 * n_, m = memberCount(), k = internalMomentCount();
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(6 * n_, 6 * n_);
  G.topRows(6) = W();
  G.block(6, 0, m, n3) = Ebar();
  G.block(6 + m, n3, k, n3) = Itilde();
  return G;
}

template class GraspMatrix<2>;
template class GraspMatrix<3>;
template class GraspMatrix<4>;
template class GraspMatrix<kDynamic>;
template class GraspMatrix<kBounded>;

}  // namespace coopmanip::grasp
