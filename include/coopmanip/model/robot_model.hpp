#pragma once

// The controller's model of one arm: its own MuJoCo model (loaded from the arm's MJCF alone, base at the
// origin) and the base pose in the world. Updated from measured q, qdot only; everything it returns is in
// world axes.

#include <mujoco/mujoco.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace coopmanip::model {

namespace detail {
struct Tree;  // the kinematic tree coopmanip's own recursive dynamics run on
              // (src/model/recursive_dynamics.hpp)
}

/// Most joints an arm may have (the arm's own joints plus its gripper). Matrices of arm size use this as
/// their fixed maximum, so nothing in the control step allocates.
inline constexpr int kMaxArmDof = 12;

using ArmVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxArmDof, 1>;
using ArmMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxArmDof, kMaxArmDof>;
/// A 6 x n Jacobian [linear; angular], row-major like MuJoCo's (each row n contiguous numbers).
using ArmJacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor, 6, kMaxArmDof>;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

/// Thrown when an arm model cannot be loaded or does not have what the controller needs.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Names the controller looks up in an arm's MJCF.
struct ArmNames {
  std::string end_effector_body = "end_effector";
  std::string grasp_site = "grasp";       // the grasp point and grasp frame, on the end-effector body
  std::string gripper_joint = "gripper";  // empty: the arm has no gripper joint
  // The wrist force/torque sensor's site: MuJoCo force and torque sensors on it measure the wrench the arm
  // applies to the hand (its body and every body below). An arm without this site has no wrist sensing.
  std::string wrist_site = "wrist_ft";
};

/// The shapes a pad geom's face is worked out for (others count as a point at their centre).
enum class PadShape { kBox, kSphere, kCapsule, kOther };

/// A pad geom of the hand: a geom of the end effector (or of a finger below it) that touches the object. A
/// pad may be several geoms on one body (spheres at a face's corners).
struct Pad {
  int body = -1;                                  // its body in the arm model
  bool on_hand = false;                           // on the end-effector body itself (a palm), not on a finger
  Eigen::Vector3d p_E = Eigen::Vector3d::Zero();  // centre, end-effector frame, fingers open (m)
  Eigen::Matrix3d R_E = Eigen::Matrix3d::Identity();  // axes, end-effector frame
  PadShape shape = PadShape::kOther;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // MuJoCo's geom size (box: half-sides; sphere, capsule:
                                                   // radius, then the capsule's half-length; m)
};

/// Const part: the arm's MuJoCo model, its base pose and the indices the controller uses.
class RobotModel {
 public:
  /// Loads an arm MJCF (one kinematic chain, fixed to its mount frame) and places it at X_WB in the world;
  /// gravity g_W is given in world axes and turned into the arm's base axes. `torque_limits` overrides the
  /// model's (one value for every joint, or one per joint; empty: the model's). Throws ModelError.
  RobotModel(const std::string& mjcf_path, const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& g_W,
             const ArmNames& names = {}, const ArmVector& torque_limits = ArmVector());

  const mjModel* mj() const { return model_.get(); }
  int dof() const { return model_->nv; }
  int endEffectorBody() const { return ee_body_; }
  int gripperDof() const { return gripper_dof_; }  // -1 without a gripper
  /// The arm's own joints: the first armDof() of the model's. The rest are the hand's fingers (the gripper
  /// joint and any joint of a body below the end effector, e.g. a mirrored second finger); they come last.
  int armDof() const { return arm_dof_; }
  bool isFinger(int dof) const { return dof >= arm_dof_; }
  /// Per joint, its position range (rad, m; -inf/+inf where the model sets none).
  const ArmVector& lowerLimits() const { return q_min_; }
  const ArmVector& upperLimits() const { return q_max_; }
  /// Per joint, its speed limit (rad/s, m/s; +inf where none): the model's custom numeric `velocity_limits`,
  /// one value per arm joint (or per joint).
  const ArmVector& velocityLimits() const { return qd_max_; }
  /// The model's name of joint `dof`.
  const char* jointName(int dof) const {
    return mj_id2name(model_.get(), mjOBJ_JOINT, model_->dof_jntid[dof]);
  }
  const Eigen::Isometry3d& X_WB() const { return X_WB_; }  // base (mount) frame in world
  const Eigen::Isometry3d& X_BW() const { return X_BW_; }  // its inverse
  const Eigen::Vector3d& p_EG() const { return p_EG_; }    // grasp point in the end-effector frame (m)
  const Eigen::Matrix3d& R_EG() const { return R_EG_; }    // grasp frame axes in the end-effector frame
  /// Per joint (N m; N for slides), what the torque may be: the override, else what the model says (an
  /// actuator on the joint with a force range, or a motor with a control range, times its gear), else
  /// infinity.
  const ArmVector& torqueLimits() const { return torque_limits_; }
  /// The hand's pads (the controller's model itself keeps no geoms): the geoms of the arm file that collide
  /// with the object (contype or conaffinity bit 0) on the end-effector body or below it.
  const std::vector<Pad>& pads() const { return pads_; }
  /// The wrist sensor's site, -1 when the arm has none; the hand it weighs: the site's body and every body
  /// below it (fingers included).
  int wristSite() const { return wrist_site_; }
  const std::vector<int>& handBodies() const { return hand_bodies_; }
  bool jointPassiveOnly() const {
    return joint_passive_only_;
  }  // passive forces are joint damping and springs

  /// The tree update() runs its own recursive dynamics on; null when the arm has a body with several joints
  /// or a ball or free joint (then MuJoCo's stages run).
  const detail::Tree* tree() const { return tree_.get(); }

 private:
  void readFullModel(const std::string& mjcf_path, const ArmNames& names);
  void indexJoints(const std::string& mjcf_path, const ArmNames& names);
  void readLimits(const std::string& mjcf_path, const ArmVector& torque_limits);

  MjModelPtr model_;
  std::shared_ptr<const detail::Tree> tree_;
  Eigen::Isometry3d X_WB_, X_BW_;
  int ee_body_ = -1;
  int gripper_dof_ = -1;
  int arm_dof_ = 0;
  ArmVector q_min_, q_max_, qd_max_;
  Eigen::Vector3d p_EG_;
  Eigen::Matrix3d R_EG_;
  bool joint_passive_only_ = true;
  ArmVector torque_limits_;
  std::vector<Pad> pads_;
  int wrist_site_ = -1;
  std::vector<int> hand_bodies_;
};

/// Per-thread part: MuJoCo data and what update() computed from the last measured state.
struct RobotData {
  explicit RobotData(const RobotModel& model);

  MjDataPtr mj;
  ArmVector q, qd;  // measured joint positions (rad, m) and velocities
  ArmVector g;      // gravity torques: what holds the arm still (N m, N)
  ArmVector h;      // all bias torques: Coriolis + centrifugal + gravity - passive (joint damping, springs)
  /// Dense Cholesky factor of A (row-major, lower, 1 / L_jj on the diagonal). For a 6-12 joint chain, solving
  /// with it beats MuJoCo's sparse LD solve, and Eigen's LLT at these sizes was slower than both
  /// (BM_ControlStep, measured).
  std::array<double, kMaxArmDof * kMaxArmDof> L{};
};

/// Brings data up to the measured state: kinematics, mass matrix and its factor, bias, passive and gravity
/// torques, the bias accelerations. For an arm whose bodies carry one hinge or slide each (model.tree()),
/// coopmanip's own recursive pass; otherwise the MuJoCo stages these need (no collision, no constraint
/// solver).
void update(const RobotModel& model, RobotData& data, const ArmVector& q, const ArmVector& qd);

/// MuJoCo's own stages for what update() needs from data.mj (positions and velocities already in it): the
/// reference the recursive pass is checked against. Leaves the unfactored dense mass matrix in data.L and the
/// bias forces (without passive forces) in data.h.
void updateWithMuJoCo(const RobotModel& model, RobotData& data);

/// Pose of a link in world.
Eigen::Isometry3d linkPose(const RobotModel& model, const RobotData& data, int body);

/// Pose of the grasp frame (end-effector grasp site) in world.
Eigen::Isometry3d graspPose(const RobotModel& model, const RobotData& data);

/// World-frame basic Jacobian [v; w] (6 x n) of link `body` at the world point p_W (which moves with the
/// link).
void jacobian(const RobotModel& model, const RobotData& data, int body, const Eigen::Vector3d& p_W,
              ArmJacobian& J_W);

/// Jdot qdot of the same point: its acceleration [a; alpha] (world) when qddot = 0, gravity left out.
Vector6 biasAcceleration(const RobotModel& model, const RobotData& data, int body,
                         const Eigen::Vector3d& p_W);

/// X = Y A^-1: each of the 6 rows of Y (a Jacobian) solved with the arm model's factor A = L L^T.
void solveMassRows(const RobotModel& model, const RobotData& data, const ArmJacobian& Y, ArmJacobian& X);

/// X = Y L^-T with A = L L^T: half of solveMassRows (its forward substitutions). Then J A^-1 J^T = X X^T and
/// J A^-1 x = X (L^-1 x), which is all the operational-space terms need.
void solveFactorRows(const RobotModel& model, const RobotData& data, const ArmJacobian& Y, ArmJacobian& X);

/// x = L^-1 b with A = L L^T.
void solveFactor(const RobotModel& model, const RobotData& data, const ArmVector& b, ArmVector& x);

/// A x (mass matrix times a joint vector).
void multiplyMass(const RobotModel& model, const RobotData& data, const ArmVector& x, ArmVector& out);

}  // namespace coopmanip::model
