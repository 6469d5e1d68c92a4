#pragma once

// Whether a cell can do its task, before any physics (docs/theory.md, "The feasibility check"): the object's
// path sampled at `rate`, every arm's grasp site kept on its grasp frame as the object moves (inverse kinematics
// continued from the last sample), and per arm
//   - reach: the grasp site's residual (a pose out of reach, or beyond a joint's range);
//   - the least joint-limit margin and the least manipulability (smallest singular value of the grasp
//     Jacobian), and when;
//   - a branch change: a jump in joint space between two samples;
//   - the peak predicted joint torques, tau = A(q) qddot + h(q, qdot) + J_G^T [f_i; m_i], with qdot, qddot
//     from the samples and [f_i; m_i] the arm's share of the object's wrench [m (a - g); I alpha + w x I w]
//     through the grasp matrix with the setpoint's internal forces (the augmented object model's split);
//   - collisions between arms, within an arm, or of an arm with the object but through its hand.
// Each limit passed is one failure naming the arm, the time and the limit.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "coopmanip/sim/closed_loop.hpp"

namespace coopmanip::sim {

struct FeasibilityOptions {
  double rate = 100.0;               // Hz: path samples
  double duration = 10.0;            // s of the trajectory's clock
  double limit_margin = 0.0873;      // rad (m): closer to a joint's limit than this fails (5 deg)
  double manipulability_min = 0.01;  // below it the grasp Jacobian is near singular: fails
  double jump = 0.35;                // rad (m): a joint moving more than this between two samples: a branch change
  double reach_position = 1e-3;      // m: a residual past this is out of reach...
  double reach_angle = 0.0087;       // rad: ...or this (0.5 deg)
  int collision_every = 5;           // check collisions every this many samples (20 Hz at 100 Hz)
  bool stop_at_failure = false;      // followGrasp: stop at the first sample that fails (asks only whether it follows)
};

/// What one arm does along the path.
struct ArmFeasibility {
  double margin = std::numeric_limits<double>::infinity();  // rad (m), the least joint-limit margin...
  double margin_t = 0.0;                                    // ...when (s)...
  int margin_joint = -1;                                    // ...and of which joint (-1: none has a range)
  double manipulability = std::numeric_limits<double>::infinity();
  double manipulability_t = 0.0;
  double reach_error = 0.0;  // m, the largest grasp-site residual...
  double reach_angle = 0.0;  // rad, and angle
  double reach_t = 0.0;
  double torque_ratio = 0.0;  // the largest |tau_j| / limit_j...
  int torque_joint = -1;
  double torque = 0.0, torque_limit = 0.0, torque_t = 0.0;  // N m (N), s
  double jump = 0.0, jump_t = 0.0;  // rad (m): the largest step between two samples
};

struct FeasibilityFailure {
  int arm = -1;
  double t = 0.0;
  std::string message;  // "right: out of reach by 34 mm at t = 2.40 s"
};

struct FeasibilityReport {
  std::vector<ArmFeasibility> arms;
  std::vector<FeasibilityFailure> failures;  // in time order
  int samples = 0;
  bool feasible() const { return failures.empty(); }
};

/// The desired states at `options.rate` over `options.duration` from the trajectory's start.
std::vector<control::DesiredState> samplePath(const control::TrajectoryConfig& trajectory,
                                              const FeasibilityOptions& options);

/// One arm along the path from its pose q0, its grasp site kept on X_WC(t) X_CG by inverse kinematics continued
/// from sample to sample: reach, joint-limit margin, manipulability and jumps (no torques, no collisions:
/// those need the whole cell). The joints at each sample and the grasp site's pose go to q_path and X_WG_path
/// when given. With `options.stop_at_failure` it stops at the first sample past one of those limits.
ArmFeasibility followGrasp(const model::RobotModel& robot, const model::ArmVector& q0, const Eigen::Isometry3d& X_CG,
                           const std::vector<control::DesiredState>& path, const FeasibilityOptions& options,
                           std::vector<model::ArmVector>* q_path = nullptr,
                           std::vector<Eigen::Isometry3d>* X_WG_path = nullptr);

/// The failures one arm's figures show (reach, margin, manipulability, jump, torque), each a line naming the
/// arm `name` (index i), the time and the limit.
void judgeArm(const model::RobotModel& robot, const std::string& name, int i, const ArmFeasibility& f,
              const FeasibilityOptions& options, std::vector<FeasibilityFailure>& out);

/// Checks the task of `model`'s cell: its object following the setpoint's trajectory from t = 0, each arm's
/// grasp frame on the object given in X_CG (one per arm, in the object's COM frame, the one the trajectory
/// moves) or, where an entry is empty (or missing), where the arm's grasp site is at the initial pose.
FeasibilityReport checkFeasibility(const LoopModel& model, const control::Setpoint<kN>& setpoint,
                                   const std::vector<std::optional<Eigen::Isometry3d>>& X_CG,
                                   const FeasibilityOptions& options = {});

}  // namespace coopmanip::sim
