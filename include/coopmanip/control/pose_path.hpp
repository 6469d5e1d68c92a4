#pragma once

// A full-pose path of the object frame: position and orientation over time, with their first and second
// derivatives, never through Euler angles (docs/theory.md, "Full-pose paths").
//
//   waypoints: each segment k -> k+1 a minimum-jerk move, s(u) = 10u^3 - 15u^4 + 6u^5, u = (t - t_k) / T_k:
//                p(t) = p_k + s (p_k+1 - p_k)
//                R(t) = R_k Exp(s phi_k),   phi_k = Log(R_k^T R_k+1)  (object axes of waypoint k)
//              so velocity and acceleration are continuous and zero at every waypoint (the object comes to
//              rest there), and w = sdot R_k phi_k, alpha = sddot R_k phi_k (world).
//   samples:   a uniform cubic B-spline in cumulative form through evenly spaced samples (a CSV), on R^3 and
//              on SO(3) (Kim, Kim and Shin 1995): R(u) = C_i Prod_j Exp(lambda_j(u) d_j), d_j = Log(C_j-1^T C_j),
//              C^2 everywhere, the end samples tripled so it starts and ends at rest. It follows the samples
//              within h^2 |a| / 6 (h their spacing), starting one sample period before the first and ending
//              one after the last.
// Before the first time and after the last the path holds its end pose.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace coopmanip::control {

struct DesiredState;

/// One pose of the object frame at a time: position (m, world) and orientation (object axes in world).
struct PoseSample {
  double t = 0.0;  // s, from the trajectory's start
  Eigen::Vector3d p_WO = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WO = Eigen::Quaterniond::Identity();
};

class PosePath {
 public:
  enum class Kind { kWaypoints, kSamples };

  /// Minimum-jerk segments through `waypoints` (at least one; times strictly increasing). Throws
  /// std::invalid_argument naming the waypoint (1-based) whose time does not increase.
  static PosePath throughWaypoints(std::vector<PoseSample> waypoints);
  /// A cumulative cubic B-spline on `samples` (at least two; evenly spaced in time within 1 %). Throws
  /// std::invalid_argument naming the first sample out of step.
  static PosePath throughSamples(std::vector<PoseSample> samples);

  Kind kind() const { return kind_; }
  const std::vector<PoseSample>& points() const { return points_; }
  double startTime() const;  // s: where the path starts moving
  double endTime() const;    // s: where it comes to rest for good

  /// Position, orientation and their derivatives at t (world axes); allocates nothing.
  void evaluate(double t, DesiredState& out) const;

 private:
  PosePath() = default;
  void evaluateWaypoints(double t, DesiredState& out) const;
  void evaluateSamples(double t, DesiredState& out) const;

  Kind kind_ = Kind::kWaypoints;
  std::vector<PoseSample> points_;        // waypoints, or the spline's control points (ends tripled)
  std::vector<Eigen::Vector3d> phi_;      // per segment (waypoints) or per control point step (samples): Log
  double t0_ = 0.0, h_ = 0.0;             // samples: the spline's first knot and the knot spacing (s)
};

/// Exp and Log on SO(3): the rotation of a rotation vector (rad) and back (|result| <= pi).
Eigen::Quaterniond expRotation(const Eigen::Vector3d& phi);
Eigen::Vector3d logRotation(const Eigen::Quaterniond& q);

}  // namespace coopmanip::control
