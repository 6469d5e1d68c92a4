#include "coopmanip/control/pose_path.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "coopmanip/control/trajectory.hpp"

namespace coopmanip::control {

Eigen::Quaterniond expRotation(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, phi / angle));
}

Eigen::Vector3d logRotation(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // the shorter way round
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();
  return (2.0 * std::atan2(s, q.w()) / s) * q.vec();
}

namespace {

// Holds `pose` at rest.
void rest(const PoseSample& pose, DesiredState& out) { out = atRest(pose.p_WO, pose.q_WO); }

}  // namespace

PosePath PosePath::throughWaypoints(std::vector<PoseSample> waypoints) {
  if (waypoints.empty()) throw std::invalid_argument("a path needs at least one waypoint");
  PosePath path;
  path.kind_ = Kind::kWaypoints;
  for (std::size_t k = 0; k < waypoints.size(); ++k) {
    waypoints[k].q_WO.normalize();
    if (k > 0 && !(waypoints[k].t > waypoints[k - 1].t))
      throw std::invalid_argument("waypoint " + std::to_string(k + 1) + ": its time (" +
                                  std::to_string(waypoints[k].t) + " s) must be after the one before");
    if (k > 0)  // the rotation of segment k - 1 in the axes of its first waypoint
      path.phi_.push_back(logRotation(waypoints[k - 1].q_WO.conjugate() * waypoints[k].q_WO));
  }
  path.points_ = std::move(waypoints);
  return path;
}

PosePath PosePath::throughSamples(std::vector<PoseSample> samples) {
  if (samples.size() < 2) throw std::invalid_argument("a sampled path needs at least two samples");
  const std::size_t K = samples.size();
  const double h = (samples.back().t - samples.front().t) / static_cast<double>(K - 1);
  if (!(h > 0.0)) throw std::invalid_argument("the samples' times must increase");
  for (std::size_t k = 1; k < K; ++k)
    if (std::abs(samples[k].t - samples[k - 1].t - h) > 0.01 * h)
      throw std::invalid_argument("sample " + std::to_string(k + 1) + " at t = " + std::to_string(samples[k].t) +
                                  " s: samples must be evenly spaced (every " + std::to_string(h) + " s)");
  PosePath path;
  path.kind_ = Kind::kSamples;
  path.h_ = h;
  path.t0_ = samples.front().t - h;  // knot 1 (the second) sits on the first sample
  for (PoseSample& s : samples) {
    s.q_WO.normalize();
    if (!path.points_.empty() && path.points_.back().q_WO.dot(s.q_WO) < 0.0)
      s.q_WO.coeffs() = -s.q_WO.coeffs();  // a continuous sign, so each step's Log is the short one
  }
  path.points_.assign(3, samples.front());
  path.points_.insert(path.points_.end(), samples.begin() + 1, samples.end() - 1);
  path.points_.insert(path.points_.end(), 3, samples.back());
  path.phi_.assign(1, Eigen::Vector3d::Zero());
  for (std::size_t c = 1; c < path.points_.size(); ++c)
    path.phi_.push_back(logRotation(path.points_[c - 1].q_WO.conjugate() * path.points_[c].q_WO));
  return path;
}

double PosePath::startTime() const { return kind_ == Kind::kWaypoints ? points_.front().t : t0_; }

double PosePath::endTime() const {
  return kind_ == Kind::kWaypoints ? points_.back().t
                                   : t0_ + h_ * static_cast<double>(points_.size() - 3);
}

void PosePath::evaluate(double t, DesiredState& out) const {
  if (kind_ == Kind::kWaypoints)
    evaluateWaypoints(t, out);
  else
    evaluateSamples(t, out);
}

void PosePath::evaluateWaypoints(double t, DesiredState& out) const {
  if (points_.size() == 1 || t <= points_.front().t) return rest(points_.front(), out);
  if (t >= points_.back().t) return rest(points_.back(), out);
  const auto next = std::upper_bound(points_.begin(), points_.end(), t,
                                     [](double time, const PoseSample& s) { return time < s.t; });
  const std::size_t k = static_cast<std::size_t>(next - points_.begin()) - 1;
  const PoseSample& a = points_[k];
  const PoseSample& b = points_[k + 1];
  const double T = b.t - a.t;
  const double u = (t - a.t) / T;
  const double s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
  const double sd = 30.0 * u * u * (1.0 - u) * (1.0 - u) / T;
  const double sdd = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (T * T);
  const Eigen::Vector3d dp = b.p_WO - a.p_WO;
  out.p = a.p_WO + s * dp;
  out.v = sd * dp;
  out.a = sdd * dp;
  const Eigen::Vector3d& phi = phi_[k];  // axes of waypoint k
  out.q_WO = a.q_WO * expRotation(s * phi);
  const Eigen::Vector3d phi_W = a.q_WO * phi;  // the axis stays put: w and alpha lie along it
  out.w = sd * phi_W;
  out.alpha = sdd * phi_W;
}

void PosePath::evaluateSamples(double t, DesiredState& out) const {
  const std::size_t segments = points_.size() - 3;
  if (t <= t0_) return rest(points_.front(), out);
  const double x = (t - t0_) / h_;
  if (x >= static_cast<double>(segments)) return rest(points_.back(), out);
  const std::size_t i = std::min(static_cast<std::size_t>(x), segments - 1);
  const double u = x - static_cast<double>(i);
  // Cumulative cubic basis (uniform knots) and its derivatives in u.
  const double lambda[3] = {(5.0 + 3.0 * u - 3.0 * u * u + u * u * u) / 6.0,
                            (1.0 + 3.0 * u + 3.0 * u * u - 2.0 * u * u * u) / 6.0, u * u * u / 6.0};
  const double dlambda[3] = {(3.0 - 6.0 * u + 3.0 * u * u) / 6.0, (3.0 + 6.0 * u - 6.0 * u * u) / 6.0,
                             u * u / 2.0};
  const double ddlambda[3] = {u - 1.0, 1.0 - 2.0 * u, u};
  out.p = points_[i].p_WO;
  out.v.setZero();
  out.a.setZero();
  Eigen::Quaterniond R = points_[i].q_WO;
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), alpha = Eigen::Vector3d::Zero();  // body axes
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d dp = points_[i + j + 1].p_WO - points_[i + j].p_WO;
    out.p += lambda[j] * dp;
    out.v += dlambda[j] / h_ * dp;
    out.a += ddlambda[j] / (h_ * h_) * dp;
    const Eigen::Vector3d& d = phi_[i + j + 1];
    const Eigen::Quaterniond A = expRotation(lambda[j] * d);
    const Eigen::Quaterniond At = A.conjugate();
    const Eigen::Vector3d w_prev = At * w;
    alpha = At * alpha + ddlambda[j] / (h_ * h_) * d + w_prev.cross(dlambda[j] / h_ * d);
    w = w_prev + dlambda[j] / h_ * d;
    R = R * A;
  }
  out.q_WO = R.normalized();
  out.w = out.q_WO * w;
  out.alpha = out.q_WO * alpha;
}

}  // namespace coopmanip::control
