#pragma once

// What the simulation knows exactly of each grasp after a step: its contacts with the object summed, its
// weld's constraint rows, its frame. Computed once per step, when first asked (sim::graspSums): the stick,
// the grasp wrenches and the wrist sensor correction all read the same sums.

#include <Eigen/Core>
#include <array>

#include "coopmanip/grasp/grasp_layout.hpp"

namespace coopmanip::sim {

/// What one gripper's contacts apply to the object, summed.
struct ContactSum {
  Eigen::Vector3d f_W = Eigen::Vector3d::Zero();         // force on the object, world (N)
  Eigen::Vector3d m_W = Eigen::Vector3d::Zero();         // moment on the object about the grasp point (N m)
  Eigen::Vector3d tangential = Eigen::Vector3d::Zero();  // the forces' parts along the contact planes (N)
  double capacity = 0.0;          // sum of mu * normal force (N): the most friction the contacts can give
  double normal = 0.0;            // sum of normal forces (N)
  double torsion_capacity = 0.0;  // sum of mu * normal force * distance from the grasp point in the contact
                                  // plane (N m): the most twist about the normal friction can give
  double reach = 0.0;             // m: the farthest contact from the grasp point
  // The contacts of the end-effector body itself (the palm, where a sticking weld attaches; not the fingers):
  Eigen::Vector3d face_push = Eigen::Vector3d::Zero();  // sum of their normal forces on the object, world (N)
  double face_mu = 0.0;                                 // their mean friction coefficient (by normal force)
  int contacts = 0;
};

/// A weld's constraint rows: their generalized force on the object's free joint (linear world, angular body
/// axes), the moment of the three rotational ones alone, and their raw forces. No rows (an inactive weld):
/// zeros.
struct WeldRows {
  double all[6] = {0, 0, 0, 0, 0, 0};
  Eigen::Vector3d rotational_moment = Eigen::Vector3d::Zero();  // on the object, body axes (N m)
  Eigen::Vector3d raw_rotational = Eigen::Vector3d::Zero();
};

/// Every grasp's sums for one step (the first arm-count entries in use).
struct GraspSums {
  static constexpr int kArms = grasp::kMaxGrasps;
  std::array<Eigen::Vector3d, kArms> p_WG;  // grasp points, world (m)
  std::array<Eigen::Vector3d, kArms> z_W;   // grasp frames' z axes, world: the squeeze's axes
  std::array<ContactSum, kArms> contacts;   // friction grasp: each gripper's contacts with the object
  std::array<WeldRows, kArms> welds;        // weld grasp or sticking friction: each arm's weld rows
};

}  // namespace coopmanip::sim
