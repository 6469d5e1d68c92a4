#pragma once

// Inverse kinematics of one arm on its own model: the arm joints that put its grasp site (position and axes)
// on a wanted grasp frame X_WG, inside the joint ranges less a margin (docs/theory.md, "Inverse kinematics").
//
//   e = [p_WG* - p_WG ; Log(R_WG* R_WG^T)]                      (6, world; m, rad)
//   dq = J^T (J J^T + lambda^2 I)^-1 e  +  (I - J^+ J) k (q_posture - q)     (damped least squares; the
//                                                                            second term only for n > 6)
//   q <- clamp(q + dq, q_min + margin, q_max - margin)
// with J the grasp site's 6 x n world Jacobian (arm joints only; the fingers keep their positions) and lambda
// raised where J J^T is ill-conditioned (Levenberg-Marquardt's rule on the error's progress). Several
// deterministic seeds give several solutions; `rankSolutions` orders them by their joint-limit margin and
// manipulability (the smallest singular value of J).

#include <vector>

#include "coopmanip/model/robot_model.hpp"

namespace coopmanip::model {

struct IkOptions {
  double limit_margin = 0.0873;     // rad (m for slides), 5 deg: how far inside its range each joint stays
  int max_iterations = 300;
  double position_tolerance = 1e-7;  // m
  double angle_tolerance = 1e-6;     // rad
  double damping = 1e-3;            // lambda at the start (grows where a step does not help)
  double posture_gain = 0.3;        // per iteration, the null-space pull toward the posture (n > 6)
  // n > 6: go on until the self-motion has settled at the posture too; false: stop once on target (a path
  // followed sample by sample, the pull carrying on from sample to sample).
  bool settle_posture = true;
};

/// One solution: every joint of the arm (fingers as given), how close it came, and how good a pose it is.
struct IkSolution {
  ArmVector q;                    // rad, m
  double position_error = 0.0;    // m, grasp site to target
  double angle_error = 0.0;       // rad
  double limit_margin = 0.0;      // rad (m): the least distance of an arm joint with a range to it (inf: none)
  int limit_joint = -1;           // the joint it is (-1: none)
  double manipulability = 0.0;    // the smallest singular value of the grasp site's Jacobian (m/rad, 1/rad)
  int iterations = 0;
  bool converged = false;         // within both tolerances
};

/// Solves from `seed` (every joint of the arm; the fingers' entries are kept). `posture` (arm joints or every
/// joint; empty: the seed) is what a redundant arm's self-motion is pulled toward. `data` is scratch; it is
/// left at the solution's kinematics. Allocates nothing once data exists.
IkSolution solveIk(const RobotModel& model, RobotData& data, const Eigen::Isometry3d& X_WG_target,
                   const ArmVector& seed, const ArmVector& posture, const IkOptions& options = {});

/// `count` deterministic seeds for the arm: its posture (or mid-range) first, then points of a Halton
/// sequence over each joint's range (within +-pi for a joint without one); the fingers at `fingers`.
std::vector<ArmVector> ikSeeds(const RobotModel& model, int count, const ArmVector& posture, double fingers);

/// The converged solutions of several seeds, best first: larger joint-limit margin (counted up to 30 deg,
/// beyond which it no longer matters, as a fraction of it) plus larger manipulability (as a fraction of the
/// best one's); two within 0.02 of each other are a tie (a PUMA's shoulder and wrist flips score alike), which
/// the one nearer `preferred` (arm joints; empty: none) wins. The same solution found twice (a free hinge a
/// turn apart too) is kept once. Unconverged ones last, closest first.
std::vector<IkSolution> rankSolutions(std::vector<IkSolution> solutions, const ArmVector& preferred = ArmVector());

/// Fills margin, joint and manipulability of `solution` from the arm model at its q (data is scratch).
void assessPose(const RobotModel& model, RobotData& data, IkSolution& solution);

}  // namespace coopmanip::model
