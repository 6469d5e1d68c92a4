#pragma once

// The simulated world of a cell as one standalone MJCF document: floor, light and cameras framing the cell,
// each arm's model mounted at its base with every name prefixed by the arm's name ("robot1_grasp"), the
// object, and one weld per arm (inactive; the weld grasp turns them on). MuJoCo 2.2.2 cannot include one file
// twice or name-space an include, so the arms' files are read and merged here (tinyxml2), not included.
//
// What an arm file may hold: worldbody content (bodies, joints, geoms, sites, cameras, lights), <default>
// classes (kept per arm, as class "<arm name>" and its children), <asset> (file paths made absolute),
// <contact>, <equality>, <tendon>, <actuator>, <sensor>; its <compiler> angle and eulerseq must agree with
// the other arms'. Its <option>, <size>, <visual>, <keyframe> and <custom> are the cell's business and are
// left out.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "coopmanip/sim/cameras.hpp"
#include "coopmanip/sim/cell.hpp"
#include "coopmanip/sim/world.hpp"

namespace coopmanip::io {

/// The relative pose a weld holds: the object's origin in the end-effector frame and its orientation there.
struct WeldPose {
  Eigen::Vector3d p_EO = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_EO = Eigen::Quaterniond::Identity();
};

/// How the world is set up beyond the cell itself.
struct SceneOptions {
  sim::GraspType grasp = sim::GraspType::kFriction;  // weld: the welds active, the arms' collisions off
  std::optional<double> friction;  // sliding friction of the arms' colliding geoms and the object
  std::optional<double> timestep;  // s
  std::optional<double> impratio;
  /// One per arm: each weld states the relative pose it holds (relpose), so the document stands alone in
  /// MuJoCo's own tools. Empty: MuJoCo takes it from q = 0, and sim::WorldModel fixes it when it is built.
  std::vector<WeldPose> welds;
  /// The world's initial joint positions (every qpos, in the world's order), written as the keyframe
  /// `initial`: the cell at its pose in MuJoCo's own tools. Empty: none.
  std::vector<double> initial_qpos;
  /// The world's cameras (front, three_quarter, top) as the world framed them (sim::frameCellCameras). Empty:
  /// placeholders, which the world frames when it is built.
  std::vector<sim::CameraView> cameras;
};

/// The world's MJCF for `cell`. Throws InputError naming the arm's model field when an arm file cannot be
/// read or merged.
std::string composeScene(const sim::Cell& cell, const std::string& name, const SceneOptions& options = {});

}  // namespace coopmanip::io
