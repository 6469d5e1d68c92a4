#pragma once

// A cell: the arms (each its own MJCF model, mounted at a base pose in the world) and the one object they
// carry. Plain data: a scenario file describes it (io::loadScenario), io::composeScene turns it into the
// world's MJCF, and the world and the controller take their arms from it.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "coopmanip/model/robot_model.hpp"

namespace coopmanip::sim {

/// One arm of a cell.
struct CellArm {
  std::string name;        // "robot1": prefixes every name of its model in the world ("robot1_grasp")
  std::string model_file;  // MJCF of the arm alone with its gripper, base at the model's origin
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();            // mount position, world (m)
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  // mount orientation, world
  model::ArmNames names;  // in its model: end-effector body, grasp site, gripper joint ("": none)
  model::ArmVector q0;    // initial positions of every joint of the model, in its order (rad, m)
  // Per joint (N m, N), overriding the model's limits: one value for every joint, or one per joint; empty:
  // the model's (model::RobotModel::torqueLimits()).
  model::ArmVector torque_limits;
  // Its gripper's own settings (NaN: the cell's): the grip force (N), the opening past which it has lost the
  // object (its gripper joint's position, m or rad), and the speed below which it counts as settled (m/s: its
  // gripper joint's, or its hand's for an arm without a gripper).
  double gripper_force = std::numeric_limits<double>::quiet_NaN();
  double drop_gripper_q = std::numeric_limits<double>::quiet_NaN();
  double settle_speed = std::numeric_limits<double>::quiet_NaN();
};

enum class ObjectShape { kBox, kCylinder };

std::string_view objectShapeName(ObjectShape shape);
bool parseObjectShape(std::string_view name, ObjectShape& shape);

/// A box rigidly part of the object (a handle, a lug, a rib), in the object's axes.
struct ObjectPart {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // its centre, from the object's main shape's centre (m)
  Eigen::Vector3d size{0.05, 0.05, 0.05};              // full extents (m)
};

/// Where an arm grasps the object: the pose its grasp site is to take, in the object's axes from the object's
/// frame (the main shape's centre, as object.position places it). Its x axis is the approach (into the object),
/// its z axis the squeeze (docs/models.md, "Grasp frames").
struct ObjectGrasp {
  std::string arm;  // the arm's name
  Eigen::Isometry3d X_OG = Eigen::Isometry3d::Identity();
};

/// A face of the object's main shape, by its outward normal in object axes.
enum class ObjectFace { kPlusX, kMinusX, kPlusY, kMinusY, kPlusZ, kMinusZ };

/// "+x", "-x", "+y", "-y", "+z", "-z"; parse returns false for anything else.
std::string_view objectFaceName(ObjectFace face);
bool parseObjectFace(std::string_view name, ObjectFace& face);

/// The carried object: one rigid body with a free joint, its main shape and any box parts, all colliding. Its
/// mass is spread over them by volume; its frame's origin (the position the controller and the log use) is the
/// centre of mass of the whole, which is the main shape's centre when there are no parts.
struct CellObject {
  ObjectShape shape = ObjectShape::kBox;
  Eigen::Vector3d size{0.35, 0.35, 0.05};  // full extents (m); cylinder: diameter, diameter, length (along z)
  double mass = 0.5;                       // kg
  std::optional<Eigen::Vector3d> inertia;  // principal moments about the COM, object axes (kg m^2)
  Eigen::Vector3d p_WO{0.0, 0.005, 0.405};                   // position of its centre, world (m)
  Eigen::Quaterniond q_WO = Eigen::Quaterniond::Identity();  // orientation, world
  std::vector<ObjectPart> parts;
  std::vector<ObjectGrasp> grasps;  // declared grasp frames, at most one per arm (none: the arms' poses say)
};

/// The grasp frame at the centre of one face of the object's main shape, moved by `offset` (m, object axes):
/// x (the approach) along the face's inward normal; z (the squeeze) along the object's -z for a side face
/// (+-x, +-y: the pads pinch across the thickness, as every reference cell grasps), along the object's +x
/// for a +-z face; y = z x x.
Eigen::Isometry3d faceGraspFrame(const CellObject& object, ObjectFace face,
                                 const Eigen::Vector3d& offset = Eigen::Vector3d::Zero());

/// Whether p_O (object axes, from the object's frame) lies on or inside the object (its main shape or a part),
/// within `tolerance` (m).
bool onOrInside(const CellObject& object, const Eigen::Vector3d& p_O, double tolerance = 1e-3);

/// The object frame's pose in the world at the start (object.position, object.rpy_deg).
Eigen::Isometry3d objectPose(const CellObject& object);

/// The grasp declared for arm `name`, or null.
const ObjectGrasp* graspOf(const CellObject& object, const std::string& name);

/// The principal moments of inertia the object's main shape has: the given ones, else a solid of its shape
/// and mass.
Eigen::Vector3d objectInertia(const CellObject& object);

/// The whole object's mass properties in its axes: the centre of mass from the main shape's centre (m) and the
/// inertia about it (kg m^2). The given `inertia` (principal moments about the COM) wins; without parts, the
/// main shape's alone.
struct ObjectMassProperties {
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_C = Eigen::Matrix3d::Zero();
};
ObjectMassProperties objectMassProperties(const CellObject& object);

/// A fixed box of the environment (a table, a shelf, a fixture) the object may rest on. The object touches it;
/// the arms pass through it unless `collides_with_arms` (a support is where the object goes, not an obstacle
/// the arms avoid).
struct CellSupport {
  std::string name;                                         // its geom's name in the world
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();            // its centre, world (m)
  Eigen::Quaterniond q_W = Eigen::Quaterniond::Identity();  // its axes, world
  Eigen::Vector3d size{0.5, 0.5, 0.05};                     // full extents (m)
  double friction = std::numeric_limits<double>::quiet_NaN();  // sliding, with the object (NaN: the cell's)
  bool collides_with_arms = false;
};

/// Most supports a cell may have.
inline constexpr int kMaxSupports = 32;

struct Cell {
  std::vector<CellArm> arms;  // 2 to kMaxArms, names distinct
  CellObject object;
  std::vector<CellSupport> environment;  // fixed boxes, names distinct from each other and the arms'
};

/// Whether p_W lies inside the support's box grown by `margin` (m) on every side.
bool insideSupport(const CellSupport& support, const Eigen::Vector3d& p_W, double margin = 0.0);

}  // namespace coopmanip::sim
