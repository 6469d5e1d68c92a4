#include "coopmanip/model/inverse_kinematics.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace coopmanip::model {

namespace {

constexpr double kPi = 3.14159265358979323846;

// The site's pose needs only MuJoCo's kinematics and the COM-based motion subspaces (for jacobian()).
void kinematics(const RobotModel& model, RobotData& data, const ArmVector& q) {
  const mjModel* m = model.mj();
  mjData* d = data.mj.get();
  data.q = q;
  mju_copy(d->qpos, q.data(), m->nq);
  mj_kinematics(m, d);
  mj_comPos(m, d);
}

// Rotation vector of R (world axes), |result| <= pi.
Eigen::Vector3d logOf(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();
  return (2.0 * std::atan2(s, q.w()) / s) * q.vec();
}

Vector6 poseError(const Eigen::Isometry3d& target, const Eigen::Isometry3d& X_WG) {
  Vector6 e;
  e << target.translation() - X_WG.translation(), logOf(target.linear() * X_WG.linear().transpose());
  return e;
}

// The weight of an angle against a distance (m per rad): the iteration minimises |W e|^2 with W = diag(1, 1,
// 1, w, w, w), so a target out of reach is approached in position first.
constexpr double kAngleWeight = 0.2;

double errorSize(const Vector6& e) {
  return e.head<3>().squaredNorm() + kAngleWeight * kAngleWeight * e.tail<3>().squaredNorm();
}

bool limited(const RobotModel& model, int j) {
  return std::isfinite(model.lowerLimits()[j]) && std::isfinite(model.upperLimits()[j]);
}

void clampToRanges(const RobotModel& model, double margin, ArmVector& q) {
  for (int j = 0; j < model.armDof(); ++j) {
    if (!limited(model, j)) continue;
    const double lo = model.lowerLimits()[j], hi = model.upperLimits()[j];
    if (hi - lo <= 2.0 * margin)
      q[j] = 0.5 * (lo + hi);
    else
      q[j] = std::clamp(q[j], lo + margin, hi - margin);
  }
}

// An unlimited hinge's angle in (-pi, pi]: the same pose, one name for it.
void wrapFreeHinges(const RobotModel& model, ArmVector& q) {
  const mjModel* m = model.mj();
  for (int j = 0; j < model.armDof(); ++j)
    if (!limited(model, j) && m->jnt_type[m->dof_jntid[j]] == mjJNT_HINGE)
      q[j] = std::remainder(q[j], 2.0 * kPi);
}

}  // namespace

void assessPose(const RobotModel& model, RobotData& data, IkSolution& s) {
  kinematics(model, data, s.q);
  s.limit_margin = std::numeric_limits<double>::infinity();
  s.limit_joint = -1;
  for (int j = 0; j < model.armDof(); ++j) {
    if (!limited(model, j)) continue;
    const double margin = std::min(s.q[j] - model.lowerLimits()[j], model.upperLimits()[j] - s.q[j]);
    if (margin < s.limit_margin) {
      s.limit_margin = margin;
      s.limit_joint = j;
    }
  }
  ArmJacobian J;
  const Eigen::Isometry3d X_WG = graspPose(model, data);
  jacobian(model, data, model.endEffectorBody(), X_WG.translation(), J);
  for (int j = model.armDof(); j < model.dof(); ++j) J.col(j).setZero();
  const Matrix6 JJt = J * J.transpose();
  const Eigen::SelfAdjointEigenSolver<Matrix6> eig(JJt, Eigen::EigenvaluesOnly);
  s.manipulability = std::sqrt(std::max(eig.eigenvalues()[0], 0.0));
}

IkSolution solveIk(const RobotModel& model, RobotData& data, const Eigen::Isometry3d& target,
                   const ArmVector& seed, const ArmVector& posture, const IkOptions& options) {
  const int n = model.dof(), na = model.armDof();
  IkSolution s;
  s.q = seed;
  clampToRanges(model, options.limit_margin, s.q);
  ArmVector goal = seed;  // the posture the self-motion is pulled toward (arm joints)
  if (posture.size() >= na) goal.head(na) = posture.head(na);
  kinematics(model, data, s.q);
  Vector6 e = poseError(target, graspPose(model, data));
  double size = errorSize(e);
  double lambda = options.damping;
  ArmJacobian J;
  ArmVector dq(n), trial(n);
  const bool redundant = na > 6;
  double self_motion = redundant ? 1.0 : 0.0;  // rad: the last null-space step (a redundant arm's)
  int rejected = 0;                             // steps in a row that did not lower the error
  for (s.iterations = 0; s.iterations < options.max_iterations; ++s.iterations) {
    const bool on_target =
        e.head<3>().norm() < options.position_tolerance && e.tail<3>().norm() < options.angle_tolerance;
    if (on_target) s.converged = true;
    if (on_target && (self_motion < 1e-5 || !options.settle_posture)) break;
    jacobian(model, data, model.endEffectorBody(), graspPose(model, data).translation(), J);
    for (int j = na; j < n; ++j) J.col(j).setZero();  // the fingers stay as they are
    J.bottomRows<3>() *= kAngleWeight;
    Vector6 We = e;
    We.tail<3>() *= kAngleWeight;
    Matrix6 JJt = J * J.transpose();
    JJt.diagonal().array() += lambda * lambda;
    const Eigen::LLT<Matrix6> factor(JJt);
    dq.noalias() = J.transpose() * factor.solve(We);
    if (redundant) {  // (I - J^+ J) k (goal - q): the self-motion toward the posture, no motion of the site
      ArmVector pull = options.posture_gain * (goal - s.q);
      pull.tail(n - na).setZero();
      const Vector6 Jp = J * pull;
      pull.noalias() -= J.transpose() * factor.solve(Jp);
      self_motion = pull.norm();
      dq += pull;
    }
    trial = s.q + dq;
    clampToRanges(model, options.limit_margin, trial);
    kinematics(model, data, trial);
    const Vector6 e_trial = poseError(target, graspPose(model, data));
    const double trial_size = errorSize(e_trial);
    // A redundant arm's self-motion may cost a little error (to second order); anything more is a step too long.
    if (trial_size < size || (redundant && trial_size < 1.01 * size + 1e-14)) {
      s.q = trial;
      e = e_trial;
      size = trial_size;
      lambda = std::max(0.5 * lambda, 1e-6);
      rejected = 0;
    } else {
      kinematics(model, data, s.q);
      lambda = std::min(4.0 * lambda, 10.0);
      if (++rejected == 10) break;  // no step helps, even short ones: a local minimum (or out of reach)
    }
  }
  s.converged = e.head<3>().norm() < options.position_tolerance && e.tail<3>().norm() < options.angle_tolerance;
  wrapFreeHinges(model, s.q);
  s.position_error = e.head<3>().norm();
  s.angle_error = e.tail<3>().norm();
  assessPose(model, data, s);
  return s;
}

std::vector<ArmVector> ikSeeds(const RobotModel& model, int count, const ArmVector& posture, double fingers) {
  static constexpr int kPrimes[kMaxArmDof] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37};
  const int n = model.dof(), na = model.armDof();
  std::vector<ArmVector> seeds;
  ArmVector first = ArmVector::Constant(n, fingers);
  for (int j = 0; j < na; ++j)
    first[j] = posture.size() >= na ? posture[j]
               : limited(model, j)  ? 0.5 * (model.lowerLimits()[j] + model.upperLimits()[j])
                                    : 0.0;
  seeds.push_back(first);
  for (int k = 1; static_cast<int>(seeds.size()) < count; ++k) {
    ArmVector q = first;
    for (int j = 0; j < na; ++j) {
      double h = 0.0, f = 1.0;  // the radical inverse of k in base kPrimes[j]
      for (int i = k; i > 0; i /= kPrimes[j]) {
        f /= kPrimes[j];
        h += f * (i % kPrimes[j]);
      }
      q[j] = limited(model, j) ? model.lowerLimits()[j] + h * (model.upperLimits()[j] - model.lowerLimits()[j])
                               : -kPi + 2.0 * kPi * h;
    }
    seeds.push_back(q);
  }
  return seeds;
}

namespace {

// Joint-space distance, a whole turn counting as none (two angles 2 pi apart are one pose of a free hinge;
// a limited joint's range is shorter than a turn, so it cannot hold both).
double jointDistance(const ArmVector& a, const ArmVector& b, int joints) {
  double sum = 0.0;
  for (int j = 0; j < joints; ++j) sum += std::pow(std::remainder(a[j] - b[j], 2.0 * kPi), 2);
  return std::sqrt(sum);
}

}  // namespace

std::vector<IkSolution> rankSolutions(std::vector<IkSolution> solutions, const ArmVector& preferred) {
  double best_manipulability = 1e-12;
  for (const IkSolution& s : solutions)
    if (s.converged) best_manipulability = std::max(best_manipulability, s.manipulability);
  const double cap = 30.0 * kPi / 180.0;
  const auto score = [&](const IkSolution& s) {
    return std::min(s.limit_margin, cap) / cap + s.manipulability / best_manipulability;
  };
  const auto near = [&](const IkSolution& s) {
    return preferred.size() == 0 ? 0.0
                                 : jointDistance(s.q, preferred, static_cast<int>(std::min(preferred.size(), s.q.size())));
  };
  std::stable_sort(solutions.begin(), solutions.end(), [&](const IkSolution& a, const IkSolution& b) {
    if (a.converged != b.converged) return a.converged;
    if (!a.converged) return a.position_error + 0.1 * a.angle_error < b.position_error + 0.1 * b.angle_error;
    const double sa = score(a), sb = score(b);
    if (std::abs(sa - sb) > 0.02) return sa > sb;  // within 1 % of each: a tie, the nearer one first
    return near(a) < near(b);
  });
  std::vector<IkSolution> distinct;
  for (IkSolution& s : solutions) {
    const bool seen = std::any_of(distinct.begin(), distinct.end(), [&](const IkSolution& d) {
      return d.converged == s.converged && jointDistance(d.q, s.q, static_cast<int>(s.q.size())) < 1e-3;
    });
    if (!seen) distinct.push_back(std::move(s));
  }
  return distinct;
}

}  // namespace coopmanip::model
