#include "coopmanip/control/internal_forces.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace coopmanip::control {

using model::Matrix6;
using model::Vector6;

namespace {

/// A smooth max(a, b) and its derivatives: (a + b + sqrt((a - b)^2 + beta^2)) / 2 overestimates by at most
/// beta / 2.
struct SmoothMax {
  double value, da, db, dd;  // dd = d2/da2 = d2/db2 = -d2/dadb
  SmoothMax(double a, double b, double beta) {
    const double r = std::sqrt((a - b) * (a - b) + beta * beta);
    value = 0.5 * (a + b + r);
    da = 0.5 * (1.0 + (a - b) / r);
    db = 0.5 * (1.0 - (a - b) / r);
    dd = 0.5 * beta * beta / (r * r * r);
  }
};

/// One term of the max: a value with its derivatives.
struct Term {
  double value;
  Vector6 grad;
  Matrix6 hess;
};

/// smax(a, b) of two terms, derivatives by the chain rule.
Term smax(const Term& a, const Term& b, double beta) {
  const SmoothMax s(a.value, b.value, beta);
  Term t;
  t.value = s.value;
  t.grad = s.da * a.grad + s.db * b.grad;
  const Vector6 diff = a.grad - b.grad;
  t.hess = s.da * a.hess + s.db * b.hess + s.dd * diff * diff.transpose();
  return t;
}

/// sqrt(z^T D z + beta^2) for a projector-like D, with its derivatives.
Term norm(const Matrix6& D, const Vector6& z, double beta) {
  Term t;
  const Vector6 Dz = D * z;
  t.value = std::sqrt(z.dot(Dz) + beta * beta);
  t.grad = Dz / t.value;
  t.hess = (D - t.grad * t.grad.transpose()) / t.value;
  return t;
}

/// A grasp's smoothed least grip force g(z), z = [f; m] (world, about the grasp point), with its gradient and
/// Hessian in z.
Term gripNeed(const InternalForceSettings& s, const GraspContact& c, const Eigen::Vector3d& n, const Vector6& z) {
  const double beta = s.smoothing;
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - n * n.transpose();  // across the closing axis
  const double palm = c.palm ? 1.0 : 0.0;
  Vector6 dn = Vector6::Zero();  // d(n.f)/dz
  dn.head<3>() = n;
  const double fn = dn.dot(z);
  // The friction cone: sqrt(|P f|^2 + (n.m / r)^2) <= eta mu (2 g + palm n.f).
  Matrix6 D = Matrix6::Zero();
  D.topLeftCorner<3, 3>() = P;
  if (c.torsion_radius > 0.0)
    D.bottomRightCorner<3, 3>() = n * n.transpose() / (c.torsion_radius * c.torsion_radius);
  const double k = 1.0 / (s.margin * s.friction);
  const Term u = norm(D, z, beta * s.margin * s.friction);  // rounded so that the grip's rounding is beta
  Term cone{0.5 * (k * u.value - palm * fn), 0.5 * (k * u.grad - palm * dn), 0.5 * k * u.hess};
  // The pads' pressure holds the tilting moments: |P m| <= eta a (2 g + palm n.f), a the pads' half-side.
  Term tilt{0.0, Vector6::Zero(), Matrix6::Zero()};
  const bool tilts = c.half_side > 0.0;
  if (tilts) {
    Matrix6 Dm = Matrix6::Zero();
    Dm.bottomRightCorner<3, 3>() = P;
    // The moment norm is rounded by beta times eta a (N m), so that the grip it asks for is rounded by beta
    // (N): rounding it by beta itself overstated a small pad's need by beta / (2 eta a), 3.6 N for a Panda's
    // (and the cone's by beta / (2 eta mu)).
    const Term t = norm(Dm, z, beta * s.margin * c.half_side);
    const double kt = 1.0 / (s.margin * c.half_side);
    tilt = {0.5 * (kt * t.value - palm * fn), 0.5 * (kt * t.grad - palm * dn), 0.5 * kt * t.hess};
  }
  // Every pad pressed: a palm's pad carries g + n.f >= 0, two fingers' g -+ n.f / 2 >= 0.
  Term pressed;
  if (c.palm) {
    pressed = {-fn, -dn, Matrix6::Zero()};
  } else {
    const double v = std::sqrt(fn * fn + beta * beta);
    pressed = {0.5 * v, 0.5 * fn / v * dn, 0.5 * beta * beta / (v * v * v) * dn * dn.transpose()};
  }
  const Term least{s.grip_min, Vector6::Zero(), Matrix6::Zero()};
  Term g = smax(smax(least, cone, beta), pressed, beta);
  if (tilts) g = smax(g, tilt, beta);
  return g;
}

bool finiteProblem(const InternalForceProblem& p) {
  for (int i = 0; i < p.grasps; ++i)
    if (!p.a[i].allFinite() || !p.B[i].leftCols(p.unknowns).allFinite() || !p.n_W[i].allFinite()) return false;
  return true;
}

/// The objective sum_i g_i(y) + lambda/2 |y|^2 (smoothed).
double objective(const InternalForceSettings& s, const InternalForceProblem& p, const InternalVector& y) {
  double phi = 0.5 * s.weight * y.squaredNorm();
  for (int i = 0; i < p.grasps; ++i) {
    if (!p.contact[i].has_pads) continue;
    const Vector6 z = p.a[i] + p.B[i].leftCols(p.unknowns) * y;
    phi += gripNeed(s, p.contact[i], p.n_W[i], z).value;
  }
  return phi;
}

}  // namespace

namespace {

// The points a pad geom presses the object with when the closing axis is n (end-effector frame): a sphere its
// centre, a capsule its segment's ends, a box the corners of its face across n, other shapes their centre.
void facePoints(const model::Pad& pad, const Eigen::Vector3d& n, std::vector<Eigen::Vector3d>& points) {
  if (pad.shape == model::PadShape::kBox) {
    const Eigen::Vector3d n_P = pad.R_E.transpose() * n;
    int normal_axis = 0;
    n_P.cwiseAbs().maxCoeff(&normal_axis);
    const int a = (normal_axis + 1) % 3, b = (normal_axis + 2) % 3;
    for (const double sa : {-1.0, 1.0})
      for (const double sb : {-1.0, 1.0})
        points.push_back(pad.p_E + sa * pad.size[a] * pad.R_E.col(a) + sb * pad.size[b] * pad.R_E.col(b));
  } else if (pad.shape == model::PadShape::kCapsule) {
    points.push_back(pad.p_E - pad.size[1] * pad.R_E.col(2));
    points.push_back(pad.p_E + pad.size[1] * pad.R_E.col(2));
  } else {
    points.push_back(pad.p_E);
  }
}

}  // namespace

GraspContact graspContact(const model::RobotModel& robot) {
  GraspContact c;
  if (robot.gripperDof() >= 0) c.grip_max = robot.torqueLimits()[robot.gripperDof()];
  const std::vector<model::Pad>& pads = robot.pads();
  if (pads.size() < 2 || robot.gripperDof() < 0) return c;
  // Two pad bodies, each pad all the colliding geoms on it; a pad on the hand itself first (the palm).
  int first = -1, second = -1;
  for (const model::Pad& pad : pads)
    if (pad.on_hand && first < 0) first = pad.body;
  c.palm = first >= 0;
  for (const model::Pad& pad : pads) {
    if (first < 0)
      first = pad.body;
    else if (pad.body != first && second < 0)
      second = pad.body;
  }
  if (second < 0) return c;
  const auto centre = [&](int body) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
    for (const model::Pad& pad : pads)
      if (pad.body == body) sum += pad.p_E, ++count;
    return Eigen::Vector3d(sum / count);
  };
  const Eigen::Vector3d gap = centre(second) - centre(first);
  if (gap.norm() < 1e-9) return c;
  c.n_E = gap.normalized();
  c.has_pads = true;
  std::vector<const model::Pad*> face;  // the first pad's geoms
  for (const model::Pad& pad : pads)
    if (pad.body == first) face.push_back(&pad);
  if (face.size() == 1 && face[0]->shape != model::PadShape::kBox) {
    // One round pad: its radius stands for its face.
    c.half_side = face[0]->size[0];
    c.torsion_radius = 2.0 / 3.0 * c.half_side;
    return c;
  }
  // The face: the points the first pad's geoms press with, in the plane across the closing axis about their
  // centre. It tips over its nearest edge: the tilting moment it holds is the normal force times the least,
  // over the directions u in the plane, of the farthest point along u.
  std::vector<Eigen::Vector3d> points;
  for (const model::Pad* pad : face) facePoints(*pad, c.n_E, points);
  Eigen::Vector3d mid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mid += p;
  mid /= static_cast<double>(points.size());
  // The farthest point along u is a maximum of sinusoids in u's angle: its least is where two points are
  // equally far, u across the line between them.
  const auto farthest = [&](const Eigen::Vector3d& u) {
    double most = 0.0;
    for (const Eigen::Vector3d& p : points) most = std::max(most, u.dot(p - mid));
    return most;
  };
  double half = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < points.size(); ++a)
    for (std::size_t b = a + 1; b < points.size(); ++b) {
      const Eigen::Vector3d across = c.n_E.cross(points[b] - points[a]);
      if (across.norm() < 1e-12) continue;
      const Eigen::Vector3d u = across.normalized();
      half = std::min({half, farthest(u), farthest(-u)});
    }
  c.half_side = std::isfinite(half) ? half : 0.0;
  if (face.size() == 1) {
    c.torsion_radius = 2.0 / 3.0 * c.half_side;  // a box face pressed evenly: a disc's torsional friction
  } else {
    // Separate contact points pressed alike: each resists twist with its friction at its distance.
    double radius = 0.0;
    for (const Eigen::Vector3d& p : points) {
      const Eigen::Vector3d r = p - mid;
      radius += (r - r.dot(c.n_E) * c.n_E).norm();
    }
    c.torsion_radius = radius / static_cast<double>(points.size());
  }
  return c;
}

namespace {

/// The exact (unsmoothed) loads of grasp i at y: tangential with torsion, tilting moment, normal force.
struct PadLoads {
  double tangential, tilt, fn;
};

PadLoads padLoads(const GraspContact& c, const Eigen::Vector3d& n, const Vector6& z) {
  const Eigen::Vector3d f = z.head<3>(), m = z.tail<3>();
  const double fn = n.dot(f), mn = n.dot(m);
  const double torsion = c.torsion_radius > 0.0 ? mn / c.torsion_radius : 0.0;
  return {std::sqrt((f - fn * n).squaredNorm() + torsion * torsion), (m - mn * n).norm(), fn};
}

Vector6 padLoad(const InternalForceProblem& p, int i, const InternalVector& y) {
  return p.a[i] + p.B[i].leftCols(p.unknowns) * y;
}

}  // namespace

double neededGrip(const InternalForceSettings& s, const GraspContact& c, const Eigen::Vector3d& n_W,
                  const Vector6& w) {
  const PadLoads l = padLoads(c, n_W, w);
  const double palm = c.palm ? l.fn : 0.0;
  double need = std::max({s.grip_min, 0.5 * (l.tangential / (s.margin * s.friction) - palm),
                          c.palm ? -l.fn : 0.5 * std::abs(l.fn)});
  if (c.half_side > 0.0) need = std::max(need, 0.5 * (l.tilt / (s.margin * c.half_side) - palm));
  return need;
}

double frictionUse(const InternalForceSettings& s, const GraspContact& c, const Eigen::Vector3d& n_W,
                   const Vector6& w, double grip) {
  const PadLoads l = padLoads(c, n_W, w);
  const double normal = 2.0 * grip + (c.palm ? l.fn : 0.0);
  return normal > 0.0 ? l.tangential / (s.friction * normal) : std::numeric_limits<double>::infinity();
}

double neededGrip(const InternalForceSettings& s, const InternalForceProblem& p, int i,
                  const InternalVector& y) {
  return neededGrip(s, p.contact[i], p.n_W[i], padLoad(p, i, y));
}

double frictionUse(const InternalForceSettings& s, const InternalForceProblem& p, int i, const InternalVector& y,
                   double grip) {
  return frictionUse(s, p.contact[i], p.n_W[i], padLoad(p, i, y), grip);
}

namespace {

// Each grasp's grip at the solution out.y: what it needs, at most its gripper's (then out.feasible is false),
// and the friction use it gives.
void assignGrips(const InternalForceSettings& s, const InternalForceProblem& p, InternalForceSolution& out) {
  const InternalVector& y = out.y;
  for (int i = 0; i < p.grasps; ++i) {
    const GraspContact& c = p.contact[i];
    if (!c.has_pads) {
      out.grip[i] = s.grip_min;
      out.friction_use[i] = 0.0;
      continue;
    }
    const Vector6 z = p.a[i] + p.B[i].leftCols(p.unknowns) * y;
    double g = gripNeed(s, c, p.n_W[i], z).value;
    if (g > c.grip_max) {
      out.feasible = false;
      g = c.grip_max;
    }
    out.grip[i] = g;
    out.friction_use[i] = frictionUse(s, p, i, y, g);
  }
}

}  // namespace

void solveInternalForces(const InternalForceSettings& s, const InternalForceProblem& p,
                         InternalForceSolution& out) {
  const int m = p.unknowns;
  out.feasible = true;
  out.converged = false;
  out.iterations = 0;
  if (out.y.size() != m || !out.y.allFinite()) out.y.setZero(m);
  auto fallback = [&] {
    out.y.setZero(m);
    for (int i = 0; i < p.grasps; ++i) {
      out.grip[i] = s.grip_min;
      out.friction_use[i] = 0.0;
    }
  };
  if (!finiteProblem(p)) {
    fallback();
    return;
  }
  InternalVector& y = out.y;
  InternalVector grad(m), step(m), trial(m);
  InternalMatrix H(m, m);
  PadLoadMap HB(6, m);
  Eigen::LLT<InternalMatrix> llt(m);
  double phi = objective(s, p, y);
  for (int it = 0; it < s.max_iterations; ++it) {
    grad = s.weight * y;
    H.setZero();
    H.diagonal().setConstant(s.weight);
    for (int i = 0; i < p.grasps; ++i) {
      if (!p.contact[i].has_pads) continue;
      const auto B = p.B[i].leftCols(m);
      const Vector6 z = p.a[i] + B * y;
      const Term g = gripNeed(s, p.contact[i], p.n_W[i], z);
      grad.noalias() += B.transpose() * g.grad;
      HB.noalias() = g.hess * B;
      H.noalias() += B.transpose() * HB;
    }
    llt.compute(H);
    if (llt.info() != Eigen::Success) break;
    step = -llt.solve(grad);
    const double decrement = -grad.dot(step);  // the Newton decrement squared: phi - min of the quadratic, x2
    ++out.iterations;
    if (!(decrement > 2.0 * s.tolerance)) {
      out.converged = std::isfinite(decrement);
      break;
    }
    // Backtracking line search (Armijo): the smoothed objective is convex, so a step this short exists.
    double alpha = 1.0, trial_phi = phi;
    for (int ls = 0; ls < 30; ++ls) {
      trial = y + alpha * step;
      trial_phi = objective(s, p, trial);
      if (trial_phi <= phi - 0.25 * alpha * decrement) break;
      alpha *= 0.5;
    }
    if (!(trial_phi < phi)) {  // no progress possible at this precision
      out.converged = true;
      break;
    }
    y = trial;
    phi = trial_phi;
  }
  if (!y.allFinite()) {
    fallback();
    return;
  }
  assignGrips(s, p, out);
}

template <int N>
void internalForceProblem(const grasp::GraspMatrix<N>& G, const model::Vector6& F_O, const GraspContact* contacts,
                          const Eigen::Vector3d* n_W, InternalForceProblem& p,
                          typename grasp::GraspTypes<N>::Stacked& f, typename grasp::GraspTypes<N>::Stacked& m) {
  using Types = grasp::GraspTypes<N>;
  const int n = G.graspCount();
  const int members = G.memberCount(), moments = G.internalMomentCount();
  p.grasps = n;
  p.unknowns = members + moments;
  for (int i = 0; i < n; ++i) {
    p.contact[i] = contacts[i];
    p.n_W[i] = n_W[i];
    p.B[i].resize(6, p.unknowns);
  }
  typename Types::Tensions t = Types::Tensions::Zero(members);
  typename Types::InternalMoments tau = Types::InternalMoments::Zero(moments);
  // The columns of B: the grasp wrenches of each unit internal force, one O(N) solve each (G is never formed).
  auto load = [&](int column) {
    G.solve(column < 0 ? F_O : model::Vector6::Zero(), t, tau, f, m);
    for (int i = 0; i < n; ++i) {
      Vector6 z;
      z << f.template segment<3>(3 * i), m.template segment<3>(3 * i);
      if (column < 0)
        p.a[i] = z;
      else
        p.B[i].col(column) = z;
    }
  };
  load(-1);
  for (int k = 0; k < members; ++k) {
    t[k] = 1.0;
    load(k);
    t[k] = 0.0;
  }
  for (int k = 0; k < moments; ++k) {
    tau[k] = 1.0;
    load(members + k);
    tau[k] = 0.0;
  }
}

template void internalForceProblem<2>(const grasp::GraspMatrix<2>&, const model::Vector6&, const GraspContact*,
                                      const Eigen::Vector3d*, InternalForceProblem&, grasp::GraspTypes<2>::Stacked&,
                                      grasp::GraspTypes<2>::Stacked&);
template void internalForceProblem<grasp::kBounded>(const grasp::GraspMatrix<grasp::kBounded>&,
                                                    const model::Vector6&, const GraspContact*,
                                                    const Eigen::Vector3d*, InternalForceProblem&,
                                                    grasp::GraspTypes<grasp::kBounded>::Stacked&,
                                                    grasp::GraspTypes<grasp::kBounded>::Stacked&);

}  // namespace coopmanip::control
