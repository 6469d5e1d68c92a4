#pragma once

// The simulated world: a MuJoCo scene with N arms mounted on named bodies and one free object. It is the
// "real robots" of the toolkit: it takes joint torques and reports what sensors would (joint states, object
// pose and twist), plus what only a simulation knows exactly (the wrench each gripper applies to the object).

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "coopmanip/control/cooperative_controller.hpp"
#include "coopmanip/model/robot_model.hpp"

namespace coopmanip::sim {

/// Most arms a world may have.
inline constexpr int kMaxArms = 8;

/// How the grippers hold the object.
enum class GraspType {
  kFriction,  // palm and finger pads squeeze the object; only friction carries it (the homework's)
  kWeld,      // a rigid equality constraint per gripper; pad collisions off
};

std::string_view graspTypeName(GraspType type);
bool parseGraspType(std::string_view name, GraspType& type);

/// Thrown when a scene cannot be built or loaded; what() names the file and the problem.
class SimError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct WorldConfig {
  std::string scene_file;                             // MJCF scene (see expandScene)
  std::vector<std::string> arms{"robot1", "robot2"};  // mount bodies, in arm order
  std::string object_body = "object";
  GraspType grasp = GraspType::kFriction;
  std::optional<double> friction;     // override: sliding friction of pads and object
  std::optional<double> object_mass;  // override (kg); the inertia scales with it
  std::optional<double> timestep;     // override (s)
  std::optional<double> impratio;     // override: frictional-to-normal constraint impedance ratio
};

/// Reads an MJCF scene and expands `<include file="ARM.xml"/>` placed directly inside a body: the included
/// file's worldbody content goes in its place with every name prefixed by "<body name>_". MuJoCo 2.2's own
/// include cannot name-space, so the same arm file could not be included twice otherwise. Included files must
/// not use default classes or refer to names. Throws SimError.
std::string expandScene(const std::string& scene_file);

/// Indices of one arm in the world model.
struct ArmIndex {
  std::string prefix;  // "robot1"
  int mount_body = -1;
  int ee_body = -1;
  int grasp_site = -1;
  std::vector<int> qpos;  // world qpos address of each arm joint, in arm order
  std::vector<int> dof;   // world dof address of each arm joint
  int gripper = -1;       // index into qpos/dof of the gripper joint, -1 if none
  std::vector<int> pad_geoms;
  int weld = -1;  // equality constraint id (weld grasp)
};

/// Const part of the world (after the overrides of the config).
struct WorldModel {
  explicit WorldModel(const WorldConfig& config);

  model::MjModelPtr mj;
  std::vector<ArmIndex> arms;
  int object_body = -1;
  int object_qpos = -1;  // free joint: position (3), quaternion w x y z (4)
  int object_dof = -1;   // free joint: linear (world, 3), angular (body axes, 3)
  GraspType grasp = GraspType::kFriction;
  double object_thickness = 0.0;  // m, smallest extent of the object's first geom
};

/// Per-run part: MuJoCo data and the warning counters seen so far.
struct WorldData {
  explicit WorldData(const WorldModel& model);

  model::MjDataPtr mj;
  std::array<int, mjNWARNING> warnings_seen{};
};

/// Puts every arm at its initial joint positions (rad, m) at rest, the object where the scene put it, and for
/// the weld grasp fixes each weld at the relative pose of that placement.
void reset(const WorldModel& model, WorldData& data, const std::vector<model::ArmVector>& q0);

/// Joint torques for arm i, held until changed (N m, N).
void setTorques(const WorldModel& model, WorldData& data, int arm, const model::ArmVector& tau);

/// One mj_step. Returns the name of a MuJoCo warning raised during it (MuJoCo resets the state silently after
/// a bad number: this is how the safety monitor learns of it), or an empty view.
std::string_view step(const WorldModel& model, WorldData& data);

/// Measured joint state of arm i.
void armState(const WorldModel& model, const WorldData& data, int arm, control::ArmState& state);

/// Measured object state (COM, world).
void objectState(const WorldModel& model, const WorldData& data, model::ObjectState& state);

/// Pose of arm i's mount frame in world: the calibration the controller gets.
Eigen::Isometry3d basePose(const WorldModel& model, const WorldData& data, int arm);

/// What gripper i applies to the object, from the contact (friction) or weld constraint forces of the last
/// step.
struct GraspWrench {
  Eigen::Vector3d p_WG = Eigen::Vector3d::Zero();  // grasp point, world (m)
  Eigen::Vector3d f_W = Eigen::Vector3d::Zero();   // force on the object, world (N)
  Eigen::Vector3d m_W = Eigen::Vector3d::Zero();   // moment on the object about p_WG, world (N m)
  double friction_use = 0.0;  // |sum of tangential forces| / sum of mu * normal forces; 0 for welds
  int contacts = 0;           // contacts between this gripper and the object
};

/// Fills one GraspWrench per arm (wrenches.size() must equal the arm count). Allocates nothing.
void graspWrenches(const WorldModel& model, const WorldData& data, std::vector<GraspWrench>& wrenches);

}  // namespace coopmanip::sim
