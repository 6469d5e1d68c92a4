#pragma once

// An arm from its URDF, as it is: parsed by urdfdom (Debian's liburdfdom, the reference parser) and written as
// the MJCF coopmanip's arm files are (docs/scenarios.md, "An arm from a URDF"): each link a body at its joint's
// origin (full precision), its <inertial> as MuJoCo's (the inertia turned into the link's axes), revolute and
// prismatic joints with their ranges, continuous ones free, a joint's <dynamics> damping; the collision
// boxes, cylinders and spheres as geoms (meshes left out); what MuJoCo 2.2.2's own URDF import drops: every
// joint's effort limit as a motor's force range and its velocity limit as the velocity_limits coopmanip reads;
// and what a URDF cannot say, the grasp frame, as a site on the body the scenario names.

#include <string>

#include <Eigen/Geometry>

namespace coopmanip::io {

/// Where the scenario puts the grasp frame on a URDF arm (arms.<arm>.grasp_frame).
struct UrdfGraspFrame {
  std::string body;                                        // a link of the URDF: the end effector
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // m, in that link's frame
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  std::string site = "grasp";
};

/// The arm's MJCF text. Throws InputError naming the URDF and `<arm_field>.model` ("arms.left.model") for a file
/// that cannot be read or parsed, a link a joint moves without an <inertial> (or with no mass), or a joint type
/// coopmanip's arms cannot have (floating, planar); `<arm_field>.grasp_frame.body` for a grasp frame on no link.
std::string urdfArmMjcf(const std::string& urdf_path, const UrdfGraspFrame& frame, const std::string& arm_field);

/// urdfArmMjcf written once to a file named by its content in coopmanip's cache folder ($XDG_CACHE_HOME or
/// ~/.cache, /coopmanip/urdf; the system temp folder where neither is writable), for everything that loads an
/// arm by its file. Returns the file's path.
std::string urdfArmFile(const std::string& urdf_path, const UrdfGraspFrame& frame, const std::string& arm_field);

/// Whether `path` names a URDF (by its extension, .urdf).
bool isUrdf(const std::string& path);

/// Whether the URDF has a joint of that name (false for a file that does not parse).
bool urdfHasJoint(const std::string& urdf_path, const std::string& joint);

}  // namespace coopmanip::io
