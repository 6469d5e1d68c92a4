#pragma once

// A small synthetic cell of N arms for tests where the full scene is not the point: each arm a 6-DOF gantry
// (three slides, then a yaw-pitch-roll wrist; full rank at rest), mounted on a circle of 0.6 m facing its
// centre, its end effector 0.15 m from the centre at z = 0.4 (every second arm 0.35: for N >= 4 a flat layout
// cannot be braced by a 3D linkage), where a 0.3 m cylinder waits. Weld grasp.

#include <cmath>
#include <fstream>
#include <string>

#include "coopmanip/sim/closed_loop.hpp"
#include "io/cell_scene.hpp"
#include "support/gantry_arm.hpp"
#include "support/scratch.hpp"

namespace coopmanip::test {

/// A ring of n arms of this model (each `joints` joints at zero, named "<prefix>1", ...) round the 0.3 m disc,
/// weld grasp, default gains: the gantry cell's layout for any arm.
inline sim::LoopConfig ringCell(int n, const std::string& model_file, int joints, const std::string& prefix,
                                const model::ArmNames& names) {
  sim::Cell cell;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * 3.141592653589793 * i / n;
    sim::CellArm arm;
    arm.name = prefix + std::to_string(i + 1);
    arm.model_file = model_file;
    arm.p_WB = Eigen::Vector3d(0.6 * std::cos(a), 0.6 * std::sin(a), i % 2 ? -0.05 : 0.0);
    arm.q_WB = Eigen::AngleAxisd(a + 3.141592653589793, Eigen::Vector3d::UnitZ());
    arm.names = names;
    arm.q0.setZero(joints);
    cell.arms.push_back(arm);
  }
  cell.object.shape = sim::ObjectShape::kCylinder;
  cell.object.size = Eigen::Vector3d(0.3, 0.3, 0.1);
  cell.object.p_WO = Eigen::Vector3d(0.0, 0.0, 0.4);
  sim::LoopConfig config;
  io::SceneOptions options;
  options.grasp = sim::GraspType::kWeld;
  config.world.scene_xml = io::composeScene(cell, prefix + "_cell", options);
  config.world.scene_name = prefix + "_cell.xml";
  config.world.arms = cell.arms;
  config.world.grasp = sim::GraspType::kWeld;
  config.object.mass = cell.object.mass;
  config.object.I_C = sim::objectInertia(cell.object).asDiagonal();
  return config;
}

/// The gantry cell of n arms (2 to 8), weld grasp, default gains; its object a 0.5 kg disc.
inline sim::LoopConfig gantryCell(int n) {
  const std::string file = (scratchRoot() / "gantry_arm.xml").string();
  std::ofstream(file) << kGantryArm;
  model::ArmNames names;
  names.gripper_joint = "";
  return ringCell(n, file, 6, "gantry", names);
}

/// A squeeze of `tension` N on every member of a cell of `arms` arms, no internal moments.
inline control::Setpoint<sim::kN> squeeze(double tension, int arms = 3) {
  control::Setpoint<sim::kN> s;
  s.internal_tensions.setConstant(1, tension);
  s.internal_moments.setZero(grasp::internalMomentCount(arms));
  return s;
}

}  // namespace coopmanip::test
