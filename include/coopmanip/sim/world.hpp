#pragma once

// The simulated world: a MuJoCo scene with N arms mounted on named bodies and one free object (composed from
// a cell by io::composeScene). It is the "real robots" of the toolkit: it takes joint torques and reports
// what sensors would (joint states, object pose and twist), plus what only a simulation knows exactly (the
// wrench each gripper applies to the object).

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
#include "coopmanip/sim/cell.hpp"
#include "coopmanip/sim/grasp_sums.hpp"

namespace coopmanip::sim {

/// The MuJoCo the simulation is written for (mj_version()): 2.2.2. Its force/torque sensors misread active welds
/// and it keeps a weld's activation in mjModel; the world corrects and copies for exactly that version, and
/// refuses another.
inline constexpr int kMujocoVersion = 222;
static_assert(mjVERSION_HEADER == kMujocoVersion, "coopmanip's simulation is written for MuJoCo 2.2.2's headers");

/// Most arms a world may have (as many as the controller takes).
inline constexpr int kMaxArms = control::kMaxArms;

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

/// Where the simulated world differs from what the scenario (and so the controller) believes: the controller
/// keeps the scenario's values, the simulation uses these. All neutral by default.
struct ModelErrors {
  double object_mass = 1.0;                            // factor on the object's mass (and inertia)
  Eigen::Vector3d object_com = Eigen::Vector3d::Zero();  // m: offset of the object's COM, object axes
  double friction = 1.0;                               // factor on the pads' and the object's sliding friction
  std::vector<double> arm_mass;                        // factor on each arm's link masses (and inertias); one
                                                       // for every arm, one per arm, or none
  double joint_friction = 0.0;                         // N m (N): Coulomb friction on every arm joint
  // The object starts this far from where the scenario puts it (m, world) and turned this much about the
  // vertical through its frame (rad): where a pick and place finds it, by measuring it.
  Eigen::Vector3d object_shift = Eigen::Vector3d::Zero();
  double object_yaw = 0.0;
};

/// A push on the object: a force at its COM (world, N) from `at` for `duration` seconds of sim time.
struct Push {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  double at = 0.0, duration = 0.0;  // s
};

/// Static friction's memory, for the friction grasp. MuJoCo's soft friction makes a sticking contact a stiff
/// damper: under a steady tangential load it slides slowly and nothing pulls it back, so a grasp held by
/// friction creeps along the object (0.1 mm/s in the reference scene, docs/reliability.md). A real pad's
/// static friction has a memory (its pre-sliding deflection springs back). Here, while a grasp sticks, its
/// weld holds the hand where it stuck, inside MuJoCo's solver (stable at any stiffness), and is released the
/// step its force, counted with the contacts' friction, would leave the grasp's friction cone: the grasp then
/// slides on MuJoCo's contacts alone until they stick again.
struct StickConfig {
  bool enabled = true;
  double engage_use = 0.9;      // a grasp sticks when its contacts' own friction use is below this...
  double engage_speed = 0.002;  // m/s: ...and its grasp point moves slower than this on the object
  double min_normal = 1.0;      // N: ...and its contacts press with at least this much (sum of normals)
  // The weld's stiffness while it sticks: MuJoCo's solref (time constant s, damping ratio) and solimp.
  double solref[2] = {0.008, 1.0};
  double solimp[3] = {0.99, 0.999, 0.001};
};

struct WorldConfig {
  std::string scene_xml;                // the world's MJCF text (io::composeScene)
  std::string scene_name = "cell.xml";  // its name in errors and in MuJoCo's virtual file system
  std::vector<CellArm> arms;            // in arm order: arm i is mounted on body arms[i].name
  std::string object_body = "object";
  GraspType grasp = GraspType::kFriction;
  std::optional<double> friction;     // override: sliding friction of pads and object
  std::optional<double> object_mass;  // override (kg); the inertia scales with it
  std::optional<double> timestep;     // override (s)
  std::optional<double> impratio;     // override: frictional-to-normal constraint impedance ratio
  ModelErrors errors;                 // applied after the overrides
  Push push;
  StickConfig stick;                  // friction grasp only
};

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
  int wrist_force = -1, wrist_torque = -1;  // sensordata address of the wrist sensors, -1: none
  int wrist_site = -1;                      // the site they are on
  int weld = -1;        // equality constraint id (weld grasp)
  // The pads' tilt lever (m): their pressure holds a tilting moment up to this times the normal force, as the
  // controller's pad model has it (control::GraspContact::half_side); 0: unknown (the farthest contact).
  double pad_half_side = 0.0;
  model::ArmVector q0;  // initial joint positions, one per entry of qpos (rad, m)
  // The mount frame's pose, world (fixed): the calibration the controller gets.
  Eigen::Isometry3d base_W = Eigen::Isometry3d::Identity();
};

/// Const part of the world (after the overrides of the config). For the weld grasp each weld holds the
/// relative pose of the initial placement, fixed here once: nothing changes the model after it is built.
struct WorldModel {
  /// Throws SimError naming the arm and what its model lacks, or what does not fit.
  explicit WorldModel(const WorldConfig& config);

  model::MjModelPtr mj;
  std::vector<ArmIndex> arms;
  int object_body = -1;
  int object_qpos = -1;  // free joint: position (3), quaternion w x y z (4)
  int object_dof = -1;   // free joint: linear (world, 3), angular (body axes, 3)
  int ground_geom = -1;  // the floor (the world body's other geoms are the supports)
  GraspType grasp = GraspType::kFriction;
  double believed_object_mass = 0.0;  // kg, the object's mass before the model errors (the controller's)
  Push push;
  StickConfig stick;  // enabled only for a friction grasp whose arms all have a weld
};

/// Per-run part: MuJoCo data, the warning counters seen so far, and which grasps stick.
struct WorldData {
  explicit WorldData(const WorldModel& model);

  model::MjDataPtr mj;
  std::array<int, mjNWARNING> warnings_seen{};
  // Sticking friction: MuJoCo 2.2.2 keeps a weld's activation and relative pose in mjModel (3.x moved them to
  // mjData), so each run steps its own copy of the world model, in which only those change. Null: no sticking.
  model::MjModelPtr stick_model;
  std::array<bool, kMaxArms> sticking{};
  std::array<Eigen::Vector3d, kMaxArms> p_OG_last;  // each grasp point in object axes, the step before (m)
  long stick_engagements = 0, stick_releases = 0;   // since the last reset
  // The grasp sums of the state in mj (graspSums): `steps` counts the world's steps and resets, `sums_of` the
  // step the sums were computed at. Whatever runs MuJoCo on mj itself increments `steps`.
  long steps = 0;
  mutable long sums_of = -1;
  mutable GraspSums sums;
  // A push from outside the cell (a person on the live page, a Redis client): a force at the object's COM
  // (world, N) while sim time is before `hand_push_until` (s). The scripted push (WorldModel::push) adds to it;
  // `push_force` is what the last step applied of both. Neither is anything the controller measures.
  Eigen::Vector3d hand_push = Eigen::Vector3d::Zero();
  double hand_push_until = -1.0;
  Eigen::Vector3d push_force = Eigen::Vector3d::Zero();
};

/// The most a push from outside the cell may be (N): a firm hand, not a blow.
inline constexpr double kMaxHandPush = 50.0;
/// How long a push from the page lasts unless the page renews it (s of sim time): the page sends one about
/// every 100 ms while the drag lasts, so a lost page or a dropped message cannot leave the object pushed.
inline constexpr double kHandPushHold = 0.3;

/// Pushes the object with `force` (world, N; its norm at most kMaxHandPush) from now until `until` (sim time,
/// s; infinity: until the next push). A zero force ends a push.
void pushObject(WorldData& data, const Eigen::Vector3d& force, double until);

/// The grasp sums of the world's state now, computed the first time they are asked for after a step.
/// Allocates nothing.
const GraspSums& graspSums(const WorldModel& model, const WorldData& data);

/// Puts every arm at its initial joint positions at rest and the object where the scene put it.
void reset(const WorldModel& model, WorldData& data);

/// The relative pose weld i holds: the object's origin and orientation in arm i's end-effector frame.
void weldPose(const WorldModel& model, int arm, Eigen::Vector3d& p_EO, Eigen::Quaterniond& q_EO);

/// Joint torques for arm i, held until changed (N m, N).
void setTorques(const WorldModel& model, WorldData& data, int arm, const model::ArmVector& tau);

/// One mj_step. Returns the name of a MuJoCo warning raised during it (MuJoCo resets the state silently after
/// a bad number: this is how the safety monitor learns of it), or an empty view.
std::string_view step(const WorldModel& model, WorldData& data);

/// Measured joint state of arm i.
void armState(const WorldModel& model, const WorldData& data, int arm, control::ArmState& state);

/// Arm i's wrist force/torque reading (as of the last step's forward pass); false when it has no wrist
/// sensors.
bool wristReading(const WorldModel& model, const WorldData& data, int arm, control::WristReading& reading);

/// Measured object state (COM, world).
void objectState(const WorldModel& model, const WorldData& data, model::ObjectState& state);

/// What gripper i applies to the object, from the contact (friction) or weld constraint forces of the last
/// step; a sticking friction grasp's is its contacts' and its weld's.
struct GraspWrench {
  Eigen::Vector3d p_WG = Eigen::Vector3d::Zero();  // grasp point, world (m)
  Eigen::Vector3d z_W = Eigen::Vector3d::UnitZ();  // the grasp frame's z axis, world: the squeeze's axis
  Eigen::Vector3d f_W = Eigen::Vector3d::Zero();   // force on the object, world (N)
  Eigen::Vector3d m_W = Eigen::Vector3d::Zero();   // moment on the object about p_WG, world (N m)
  // |sum of tangential forces| / sum of mu * normal forces; 0 for welds. A sticking grasp's counts what its
  // weld holds (and may read above 1 in the step it lets go).
  double friction_use = 0.0;
  int contacts = 0;           // contacts between this gripper and the object
  bool sticking = false;      // friction grasp: held by static friction (its weld engaged) this step
};

/// The force the supports (the world body's geoms but the floor) put on the object, from the last step's
/// contacts (N, world). A figure of the run, not a sensor the controller has.
Eigen::Vector3d supportForce(const WorldModel& model, const WorldData& data);

/// Fills one GraspWrench per arm (wrenches.size() must equal the arm count). Allocates nothing.
void graspWrenches(const WorldModel& model, const WorldData& data, std::vector<GraspWrench>& wrenches);

}  // namespace coopmanip::sim
