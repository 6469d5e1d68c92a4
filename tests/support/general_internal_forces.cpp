#include "support/general_internal_forces.hpp"

#include <nlopt.h>

#include <cmath>
#include <vector>

namespace coopmanip::test {

namespace {

using model::Vector6;

struct Context {
  const control::InternalForceSettings* s;
  const control::InternalForceProblem* p;
  int m = 0;  // internal forces
  int evaluations = 0;
};

// One constraint: grasp i, of kind k (0 cone, 1 tilt, 2 pressed, 3 second finger pressed).
struct Constraint {
  Context* c;
  int i, kind;
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  Context& c = *static_cast<Context*>(data);
  ++c.evaluations;
  double phi = 0.0;
  for (int k = 0; k < c.m; ++k) phi += 0.5 * c.s->weight * x[k] * x[k];
  for (unsigned k = c.m; k < n; ++k) phi += x[k];
  if (grad) {
    for (int k = 0; k < c.m; ++k) grad[k] = c.s->weight * x[k];
    for (unsigned k = c.m; k < n; ++k) grad[k] = 1.0;
  }
  return phi;
}

// Each constraint as h(z, g) <= 0, with z = a + B y grasp i's wrench; the gradient through z by B.
double constraint(unsigned n, const double* x, double* grad, void* data) {
  const Constraint& k = *static_cast<Constraint*>(data);
  const Context& c = *k.c;
  const control::InternalForceProblem& p = *c.p;
  const control::GraspContact& contact = p.contact[k.i];
  const Eigen::Map<const Eigen::VectorXd> y(x, c.m);
  const auto B = p.B[k.i].leftCols(c.m);
  const Vector6 z = p.a[k.i] + B * y;
  const double g = x[c.m + k.i];
  const Eigen::Vector3d& nrm = p.n_W[k.i];
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - nrm * nrm.transpose();
  const double palm = contact.palm ? 1.0 : 0.0;
  Vector6 dn = Vector6::Zero();
  dn.head<3>() = nrm;
  const double fn = dn.dot(z);
  Vector6 dz = Vector6::Zero();  // dh/dz
  double dg = 0.0, h = 0.0;
  const double tiny = 1e-12;
  if (k.kind == 0 || k.kind == 1) {
    model::Matrix6 D = model::Matrix6::Zero();
    double scale;
    if (k.kind == 0) {
      D.topLeftCorner<3, 3>() = P;
      if (contact.torsion_radius > 0.0)
        D.bottomRightCorner<3, 3>() =
            nrm * nrm.transpose() / (contact.torsion_radius * contact.torsion_radius);
      scale = c.s->margin * c.s->friction;
    } else {
      D.bottomRightCorner<3, 3>() = P;
      scale = c.s->margin * contact.half_side;
    }
    const double u = std::sqrt(z.dot(D * z) + tiny);
    h = u - scale * (2.0 * g + palm * fn);
    dz = D * z / u - scale * palm * dn;
    dg = -2.0 * scale;
  } else if (contact.palm) {  // the palm pressed: g + n.f >= 0
    h = -fn - g;
    dz = -dn;
    dg = -1.0;
  } else {  // each finger pressed: |n.f| <= 2 g, as two linear constraints
    const double sign = k.kind == 2 ? 1.0 : -1.0;
    h = sign * fn - 2.0 * g;
    dz = sign * dn;
    dg = -2.0;
  }
  if (grad) {
    for (unsigned j = 0; j < n; ++j) grad[j] = 0.0;
    const Eigen::VectorXd dy = B.transpose() * dz;
    for (int j = 0; j < c.m; ++j) grad[j] = dy[j];
    grad[c.m + k.i] = dg;
  }
  return h;
}

}  // namespace

GeneralSolution solveInternalForcesGeneral(const control::InternalForceSettings& s,
                                           const control::InternalForceProblem& p,
                                           const Eigen::VectorXd& start) {
  Context c{&s, &p, p.unknowns, 0};
  const int n = p.unknowns + p.grasps;
  nlopt_opt opt = nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(n));
  nlopt_set_min_objective(opt, objective, &c);
  std::vector<double> lo(n, -HUGE_VAL), hi(n, HUGE_VAL);
  for (int i = 0; i < p.grasps; ++i) {
    lo[p.unknowns + i] = s.grip_min;
    hi[p.unknowns + i] = p.contact[i].grip_max;
  }
  nlopt_set_lower_bounds(opt, lo.data());
  nlopt_set_upper_bounds(opt, hi.data());
  std::vector<Constraint> constraints;
  constraints.reserve(4 * p.grasps);
  for (int i = 0; i < p.grasps; ++i) {
    if (!p.contact[i].has_pads) continue;
    constraints.push_back({&c, i, 0});
    if (p.contact[i].half_side > 0.0) constraints.push_back({&c, i, 1});
    constraints.push_back({&c, i, 2});
    if (!p.contact[i].palm) constraints.push_back({&c, i, 3});
  }
  for (Constraint& k : constraints) nlopt_add_inequality_constraint(opt, constraint, &k, 1e-9);
  nlopt_set_ftol_abs(opt, 1e-9);
  nlopt_set_maxeval(opt, 2000);
  std::vector<double> x(n, 0.0);
  if (start.size() == n) {
    for (int k = 0; k < n; ++k) x[k] = start[k];
  } else {
    for (int i = 0; i < p.grasps; ++i) x[p.unknowns + i] = s.grip_min;
  }
  double value = 0.0;
  GeneralSolution out;
  out.status = nlopt_optimize(opt, x.data(), &value);
  nlopt_destroy(opt);
  out.y = Eigen::Map<const Eigen::VectorXd>(x.data(), p.unknowns);
  for (int i = 0; i < p.grasps; ++i) out.grip[i] = x[p.unknowns + i];
  out.objective = value;
  out.evaluations = c.evaluations;
  return out;
}

double exactObjective(const control::InternalForceSettings& s, const control::InternalForceProblem& p,
                      const control::InternalForceSolution& solution) {
  double phi = 0.5 * s.weight * solution.y.squaredNorm();
  for (int i = 0; i < p.grasps; ++i)
    phi += std::max(solution.grip[i], control::neededGrip(s, p, i, solution.y));
  return phi;
}

}  // namespace coopmanip::test
