#pragma once

// A cell's initial pose from its task: the grasp frames declared on the object (object.grasps) and, for every
// arm without initial_q_deg, the joint angles that put its grasp site there, solved by inverse kinematics on
// the arm's own model from several seeds, the best kept (joint-limit margin, manipulability) among those that
// touch neither another arm nor the object but with the hand (MuJoCo's contacts in the composed world).

#include <string>
#include <vector>

#include "io/scenario.hpp"

namespace coopmanip::io {

/// Makes the declared grasps into the object's grasp frames (s.cell.object.grasps), each checked to lie on or
/// inside the object. Throws InputError naming object.grasps.<arm>.
void declareGrasps(Scenario& s);

/// Solves arm i's initial pose (s.cell.arms[i].q0, every joint; fingers at its initial_gripper) onto its grasp
/// frame at the object's start pose, and records it in s.solved. Throws InputError naming
/// object.grasps.<arm> when no seed reaches it (how far the best one stayed, and where).
void solveArmPose(Scenario& s, int arm);

/// A pick and place: every arm can reach its grasp with the object at the place (task.place), from its
/// initial pose or any of the seeds. Throws InputError naming task.place.position and the arm that cannot.
void checkPlaceReach(const Scenario& s);

/// With every arm's q0 known, checks the composed world for collisions the solved arms must not make and
/// moves each solved arm that makes one to its next solution, until none is left; an arm whose angles were
/// given is never moved. Throws InputError naming the arm and the geoms when no choice is free of them.
void resolveCollisions(Scenario& s, const SceneOptions& options);

/// The solved poses as YAML ready to paste into the scenario (initial_q_deg per arm, deg), each with a comment
/// of its residual (mm, deg), joint-limit margin (deg) and manipulability.
std::string solvedPosesYaml(const Scenario& s);

}  // namespace coopmanip::io
