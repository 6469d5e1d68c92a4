#pragma once

// What a cell's pose must not touch: MuJoCo's contacts in the composed world at its current joint positions,
// between two arms, between two links of one arm (MuJoCo leaves out a parent and its child), between an arm
// and the object through anything but its hand, or between an arm and a support that collides with arms.

#include <string>
#include <vector>

#include "coopmanip/sim/world.hpp"

namespace coopmanip::sim {

struct PoseCollision {
  int arm = -1;        // the arm (index in the world's arms)
  int other_arm = -1;  // the other arm (the same one: a self-collision), or -1: the object or a support
  std::string geom, other_geom;  // the geoms' names in the world ("left_link4_capsule")
  double depth = 0.0;            // m, how far they overlap (positive)
  bool support = false;          // other_geom is a support of the environment
};

/// The world's collisions at data's qpos (MuJoCo's position stages only; velocities untouched).
std::vector<PoseCollision> poseCollisions(const WorldModel& model, WorldData& data);

/// Per arm, how deep its hand reaches into the object at data's qpos (m; 0: not at all): a gripper closed too
/// far for the object at its grasp. The contacts of the last poseCollisions (or any position pass).
std::vector<double> handOverlaps(const WorldModel& model, const WorldData& data);

}  // namespace coopmanip::sim
