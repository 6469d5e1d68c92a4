#pragma once

// Desired object motion: position, velocity, acceleration and orientation of the object COM over time.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <string_view>

#include "coopmanip/control/pose_path.hpp"

namespace coopmanip::control {

enum class TrajectoryType {
  kSine,          // the homework's: center + amplitude sin(2 pi t / period) along world y
  kHold,          // stay at center
  kCircleXY,      // circle of radius `amplitude` in the world xy plane, starting at center, moving along +y
  kCircleYZ,      // circle in the world yz plane, starting at center, moving along +y, then up
  kPointToPoint,  // minimum-jerk move from center to target in `period` seconds, then hold
  kWaypoints,     // the full pose through timed waypoints, minimum jerk between them (`path`)
  kFile,          // the full pose through evenly spaced samples (a CSV), a C^2 spline (`path`)
};

/// "sine", "hold", "circle_xy", "circle_yz", "point_to_point", "waypoints", "file".
std::string_view trajectoryName(TrajectoryType type);
/// The inverse of trajectoryName; false if `name` is none of them.
bool parseTrajectoryType(std::string_view name, TrajectoryType& type);

struct TrajectoryConfig {
  TrajectoryType type = TrajectoryType::kSine;
  Eigen::Vector3d center{0.0, 0.0, 0.4};   // m, world
  double amplitude = 0.15;                 // m (sine amplitude, circle radius)
  double period = 3.0;                     // s (sine and circle period, point-to-point duration)
  Eigen::Vector3d target{0.0, 0.1, 0.45};  // m, world (point_to_point)
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // desired object axes in world, held
  // kWaypoints, kFile: the pose path (shared and never changed, so copying a config allocates nothing);
  // null: hold center and orientation.
  std::shared_ptr<const PosePath> path;
};

/// Desired state at one time: [linear; angular], world axes.
/// By default at rest at the world's origin, axes aligned (a sample's before any cycle fills it).
struct DesiredState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      // m
  Eigen::Vector3d v = Eigen::Vector3d::Zero();      // m/s
  Eigen::Vector3d a = Eigen::Vector3d::Zero();      // m/s^2
  Eigen::Quaterniond q_WO = Eigen::Quaterniond::Identity();  // object axes in world
  Eigen::Vector3d w = Eigen::Vector3d::Zero();      // rad/s
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero();  // rad/s^2
};

/// The object held at p (m, world) with orientation q: no velocity, no acceleration.
DesiredState atRest(const Eigen::Vector3d& p, const Eigen::Quaterniond& q);

/// The desired state t seconds after the trajectory started (t < 0 is treated as 0).
DesiredState sample(const TrajectoryConfig& config, double t);

/// Changes of trajectory while running, made smooth: over `duration` seconds from a change the desired state
/// moves from the old trajectory's to the new one's with a minimum-jerk weight, so position, velocity and
/// acceleration stay continuous (the orientation is slerped). Changes made while one is still blending chain:
/// up to kMaxStages trajectories are blended in turn.
struct TrajectoryBlend {
  static constexpr int kMaxStages = 8;
  struct Stage {
    TrajectoryConfig config;
    double clock = 0.0;  // s, when its clock started
    double since = 0.0;  // s, when it became the target
  };
  std::array<Stage, kMaxStages> stages;  // the trajectories being left, oldest first
  int count = 0;
  double since = 0.0;     // s, when the current trajectory became the target
  double duration = 1.0;  // s

  /// Records that `current` (clock started at `clock`) is left at time t.
  void leave(const TrajectoryConfig& current, double clock, double t);
  /// The desired state at t given the current trajectory's own desired state; drops finished stages.
  DesiredState apply(const DesiredState& current, double t);
};

/// Blends `from` into `to` with weight s(u), u = elapsed / duration: from when u <= 0, to when u >= 1.
DesiredState blend(const DesiredState& from, const DesiredState& to, double elapsed, double duration);

}  // namespace coopmanip::control
