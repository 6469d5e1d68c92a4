#pragma once

// Desired object motion: position, velocity, acceleration and orientation of the object COM over time.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string_view>

namespace coopmanip::control {

enum class TrajectoryType {
  kSine,          // the homework's: center + amplitude sin(2 pi t / period) along world y
  kHold,          // stay at center
  kCircleXY,      // circle of radius `amplitude` in the world xy plane, starting at center, moving along +y
  kCircleYZ,      // circle in the world yz plane, starting at center, moving along +y, then up
  kPointToPoint,  // minimum-jerk move from center to target in `period` seconds, then hold
};

/// "sine", "hold", "circle_xy", "circle_yz", "point_to_point".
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
};

/// Desired state at one time: [linear; angular], world axes.
struct DesiredState {
  Eigen::Vector3d p, v, a;   // m, m/s, m/s^2
  Eigen::Quaterniond q_WO;   // object axes in world
  Eigen::Vector3d w, alpha;  // rad/s, rad/s^2
};

/// The desired state t seconds after the trajectory started (t < 0 is treated as 0).
DesiredState sample(const TrajectoryConfig& config, double t);

}  // namespace coopmanip::control
