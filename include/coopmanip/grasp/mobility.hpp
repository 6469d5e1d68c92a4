#pragma once

#include <vector>

namespace coopmanip::grasp {

/// Degrees of freedom of N arms that rigidly grasp one object (theory.md): total = object + internal + redundant.
struct Mobility {
  int total = 0;              // sum of the arms' DOF
  int object = 6;             // motion of the object
  int internal = 0;           // internal forces and moments between the grasps: 6N - 6
  int redundant = 0;          // arm motion with the object held still: sum (n_i - 6)
  std::vector<int> per_arm;   // n_i - 6, arm by arm
};

/// The mobility count for arms of arm_dof[i] joints. Throws GraspError for fewer than two arms, or for an arm of
/// fewer than 6 DOF (it cannot hold a rigid grasp, so the count would not add up).
Mobility mobility(const std::vector<int>& arm_dof);

}  // namespace coopmanip::grasp
