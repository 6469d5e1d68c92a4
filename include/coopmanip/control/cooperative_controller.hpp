#pragma once

// The cooperative controller (theory.md, "Augmented object model"): N arms carry one object.
//
//   stabilising:  Gamma_i = J_i^T (p_L / N) - A_i k_d qdot_i + g_i        until every gripper is still
//   cooperative:  F*      = xddot_d + K_v (xdot_d - xdot) + K_p (x_d - x)  (orientation error from
//                                                                          quaternions, xdot low-pass filtered)
//                 F_i     = Lambda_i F* + mu_i                            what arm i spends on itself (at the COM)
//                 F_L     = Lambda_L F* + mu_L + p_L                      what the object needs
//                 [f; m]  = G^-1 [F_L; t_d; tau_d]                        (G rebuilt every cycle, closed form)
//                 Gamma_i = J_Gi^T [f_i; m_i] + J_i^T F_i + g_i           (each arm's gravity in joint space)
//   safe:         Gamma_i = g_i - A_i k_d qdot_i, clamped to the torque limit
//
// plus the grip force on every gripper joint. The sum of the arms' and the object's shares is the augmented
// object's F_plus = Lambda_plus F* + mu_plus + p_plus. The course's form sends all of F_plus through G^-1
// instead; that splits the arms' inertia evenly between the grasps, so unequal arms squeeze the difference
// through the object as an internal-force error (docs/run.md, "How the controller works"). The controller
// sees only measured joint states, the measured object state and its wrist sensors; it owns its own model of
// every arm. The cycle's stages, each callable alone, are in controller_stages.hpp.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "coopmanip/control/internal_forces.hpp"
#include "coopmanip/control/scheme.hpp"
#include "coopmanip/control/task.hpp"
#include "coopmanip/control/trajectory.hpp"
#include "coopmanip/control/wrist_sensing.hpp"
#include "coopmanip/grasp/grasp_matrix.hpp"
#include "coopmanip/model/augmented_object.hpp"
#include "coopmanip/model/cholesky6.hpp"
#include "coopmanip/model/robot_model.hpp"

namespace coopmanip::control {

/// Most arms a controller of run-time size may have.
inline constexpr int kMaxArms = grasp::kMaxGrasps;

/// N for a controller whose arm count (2 to kMaxArms) is known only at run time; nothing it does allocates.
inline constexpr int kAnyArms = grasp::kBounded;

/// One T per arm: N of them, or kMaxArms for kAnyArms (the first model.arms.size() in use).
template <class T, int N>
using PerArm = std::array<T, N == kAnyArms ? kMaxArms : N>;

// kIndependent: every arm under its own operational-space control, its grasp site on its own path (a pick and
// place's approach, grasp, release and retreat; control/task.hpp).
enum class Mode { kStabilising, kCooperative, kSafe, kIndependent };

/// How the cooperative phase chooses the internal forces and the grip forces.
enum class InternalForceMode {
  kFixed,    // the setpoint's tensions and internal moments, the constant gripper force
  kOptimal,  // every cycle, the least squeeze that keeps each grasp's friction use within the margin
};

/// "fixed", "optimal"; parse returns false for anything else.
std::string_view internalForceModeName(InternalForceMode mode);
bool parseInternalForceMode(std::string_view name, InternalForceMode& mode);

/// "stabilising", "cooperative", "safe", "independent"; parse returns false for anything else. The one place modes are named.
std::string_view modeName(Mode mode);
bool parseMode(std::string_view name, Mode& mode);
inline constexpr Mode kModes[] = {Mode::kStabilising, Mode::kCooperative, Mode::kSafe, Mode::kIndependent};

/// Gains and constants, fixed for a run.
struct ControllerGains {
  // s: the control period, the measurements' nominal spacing. A gap of more than two periods between two
  // measurements (a lost link to the simulation, a stalled sensor) counts as one period in the integrators
  // (the pose integral, the internal force PI, the grip's release): it is not time an error was seen.
  double period = 0.001;
  double kp = 30.0;  // 1/s^2, position and orientation
  double kv = 10.0;  // 1/s
  // The pose loop's integral (cooperative phase): F* gains ki times the integral of the pose error, the
  // integral's term bounded by integral_limit (anti-windup). It removes what the models leave steady: an
  // arm's wrong mass, joint friction. 0: off; stable for ki < kp kv.
  double ki = 0.0;                  // 1/s^3
  double integral_limit = 2.0;      // m/s^2 (rad/s^2): the most the integral adds to F*
  double gripper_force = 15.0;      // N, on every gripper joint in every mode (ControllerModel: per arm)
  double stabilise_damping = 10.0;  // 1/s, k_d of the stabilising phase
  double stabilise_speed = 0.1;     // m/s: a gripper (an arm without one: its hand) is still below this...
  int stabilise_cycles = 40;        // ...for more than this many consecutive cycles
  // The cooperative phase's start: hold the trajectory's first point and blend into the trajectory over this
  // long (minimum jerk: the desired velocity starts at zero). 0: the trajectory at once, as the homework's.
  double start_ramp = 0.0;  // s
  double velocity_filter = 0.005;  // s, time constant of the low-pass filter on the measured twist (0: off)
  // Redundant arms (more than 6 arm joints): a posture task in the null space of each arm's grasp Jacobian,
  //   Gamma_posture = N^T A (posture_kp (q_posture - q) - posture_kv qdot + limit_kp * push away from
  //   limits), N = I - Jbar J, Jbar = A^-1 J^T Lambda: dynamically consistent, it puts no wrench on the
  //   object.
  double posture_kp = 20.0;    // 1/s^2
  double posture_kv = 10.0;    // 1/s
  double limit_zone = 0.1745;  // rad (10 deg): within this of a joint's limit the push away starts
  double limit_kp = 100.0;     // 1/s^2 per rad inside the zone
  InternalForceMode internal_forces = InternalForceMode::kFixed;
  InternalForceSettings optimiser;  // kOptimal: believed mu, friction margin, least grip, weights
  double grip_release_rate = 50.0;  // N/s: a grip force falls no faster than this, rises at once
  // Sensed internal force feedback (needs every arm's wrist sensing): PI on the error between the internal
  // forces the wrist sensors measure and those chosen, y_cmd = y + kp e + ki integral(e), the correction
  // bounded (the integral stops growing at the bound: anti-windup); and a slip reflex: a grasp whose sensed
  // wrench needs more grip than it has (its friction or its tilting moment past the margin) gets that grip,
  // within the gripper's limit.
  bool internal_feedback = false;
  bool slip_reflex = true;             // with internal_feedback; off where nothing slips (rigid grasps)
  double feedback_kp = 0.0;            // N per N (N m per N m)
  double feedback_ki = 2.0;            // 1/s (faster loops ring with the pads' compliance: 10 drops the box)
  double feedback_force_limit = 10.0;  // N: the most the correction changes any tension
  double feedback_moment_limit = 1.0;  // N m: the most it changes any internal moment
  // The joint disturbance observer (cooperative phase, needs every arm's wrist sensing): what the arm's
  // joints feel beyond its model and the grasp wrench its wrist senses (joint friction, a wrong link mass),
  //   d = lowpass(A qddot + b - Gamma_last + J_G^T w_sensed),   qddot from the measured joint velocities,
  // estimated at observer_gain (1/s) and taken off the arm joints' torques, each within observer_limit.
  bool disturbance_observer = false;
  double observer_gain = 50.0;   // 1/s: the estimate's bandwidth
  double observer_limit = 10.0;  // N m (N for slides): the most it takes off any joint
  // The cooperative phase's scheme (scheme.hpp) and, where it distributes an object wrench, how. The
  // decentralized arms and the leader track in operational space with kp and kv: the object's bandwidth.
  Scheme scheme = Scheme::kAugmentedObject;
  LoadDistribution load_distribution = LoadDistribution::kVirtualLinkage;
  Impedance follower{2000.0, 200.0, 60.0, 6.0};  // leader_follower: each follower's, to its held pose
  Impedance object_impedance{600.0, 120.0, 30.0, 6.0};  // object_impedance: the object's
  double squeeze_stiffness = 3000.0;  // N/m: object_impedance, each grasp's spring toward the grasps' centroid
  double squeeze_damping = 30.0;      // N s/m: along that spring
  double safe_damping = 10.0;    // 1/s, k_d of the safe controller
  double torque_limit = 200.0;   // N m (N for slides): the safe controller's clamp
};

/// What the user may change while running: the trajectory and the internal force setpoints.
template <int N>
struct Setpoint {
  using Tensions = typename grasp::GraspTypes<N>::Tensions;
  using InternalMoments = typename grasp::GraspTypes<N>::InternalMoments;
  TrajectoryConfig trajectory;
  // N (negative: compression): one value for every member, or one per member in the grasp matrix's order.
  Tensions internal_tensions = everyMember(-15.0);
  InternalMoments internal_moments = zeroMoments();  // N m; kAnyArms: sized for the cell (5 or 3N) by its user

 private:
  static Tensions everyMember(double t) {
    if constexpr (Tensions::SizeAtCompileTime == Eigen::Dynamic)
      return Tensions::Constant(1, t);
    else
      return Tensions::Constant(t);
  }
  static InternalMoments zeroMoments() {
    if constexpr (InternalMoments::SizeAtCompileTime == Eigen::Dynamic)
      return InternalMoments();
    else
      return InternalMoments::Zero();
  }
};

/// Every member's commanded tension (N) for a grasp matrix of `members` members: the setpoint's one value for
/// each, or its own list. An empty result when the setpoint has neither 1 nor `members` values. Allocates
/// nothing.
template <int N>
typename grasp::GraspTypes<N>::Tensions memberTensions(const Setpoint<N>& setpoint, int members) {
  using Tensions = typename grasp::GraspTypes<N>::Tensions;
  const auto& t = setpoint.internal_tensions;
  if (t.size() == members) return t;
  if (t.size() == 1) return Tensions::Constant(members, t[0]);
  return Tensions(0);
}

/// Measured joint state of one arm.
struct ArmState {
  model::ArmVector q, qd;  // rad, m; rad/s, m/s
};

/// Everything the controller sees in one cycle.
template <int N>
struct Measurement {
  double t = 0.0;  // s
  PerArm<ArmState, N> arms;
  model::ObjectState object;
  PerArm<WristReading, N> wrist;  // each arm's wrist force/torque sensor...
  bool wrist_sensed = false;      // ...when every arm has one and they were read this cycle
};

/// Const part: the arms' models, the object's mass properties and the gains.
template <int N>
struct ControllerModel {
  std::vector<model::RobotModel> arms;  // N of them (2 to kMaxArms for kAnyArms)
  std::vector<std::string> arm_names;   // for messages; "arm 1", ... when empty
  model::ObjectInertia object;
  ControllerGains gains;
  Eigen::Vector3d g_W{0.0, 0.0, -9.8};  // gravity, world (m/s^2)
  // The virtual linkage's members, 0-based pairs of arms, in the order of the tensions; empty: the grasp
  // library's defaults (grasp::defaultMembers).
  std::vector<std::array<int, 2>> members;
  // Per arm, the posture target of its arm joints (rad, m) for redundant arms; an arm without one (or an
  // empty entry) holds the pose of its first measurement.
  std::vector<model::ArmVector> postures;
  // Per arm, its gripper's force (N) and the speed below which it counts as still while stabilising (m/s);
  // an arm past the end of either: gains.gripper_force, gains.stabilise_speed.
  std::vector<double> gripper_forces, settle_speeds;
  // The task: carry (the object starts in the hands; stabilising, then cooperative) or a pick and place
  // (independent, cooperative from load to unload, independent again).
  PickPlaceTask task;
};

/// Arm i's grip force (N) and settling speed (m/s): its own, or the gains'.
template <int N>
double gripperForce(const ControllerModel<N>& model, int i) {
  return i < static_cast<int>(model.gripper_forces.size()) ? model.gripper_forces[i] : model.gains.gripper_force;
}
template <int N>
double settleSpeed(const ControllerModel<N>& model, int i) {
  return i < static_cast<int>(model.settle_speeds.size()) ? model.settle_speeds[i] : model.gains.stabilise_speed;
}

/// The layout a linkage of `arms` grasps starts from before the first measurement: placeholder points
/// (grasp::placeholderLayout) and these members (0-based pairs), or the grasp library's defaults for none.
template <int N>
grasp::GraspLayout<N> initialLayout(int arms, const std::vector<std::array<int, 2>>& members) {
  grasp::GraspLayout<N> layout = grasp::placeholderLayout<N>(arms);
  if (!members.empty()) {
    typename grasp::GraspTypes<N>::Members listed(2, static_cast<int>(members.size()));
    for (std::size_t k = 0; k < members.size(); ++k) {
      listed(0, k) = members[k][0];
      listed(1, k) = members[k][1];
    }
    layout.members = listed;
  }
  return layout;
}

/// The layout the controller's linkage starts from: its arm count and its model's members.
template <int N>
grasp::GraspLayout<N> initialLayout(const ControllerModel<N>& model) {
  return initialLayout<N>(static_cast<int>(model.arms.size()), model.members);
}

/// What one cycle computed; the torques are what is sent.
template <int N>
struct ControlOutput {
  using Types = grasp::GraspTypes<N>;
  Mode mode = Mode::kStabilising;
  PerArm<model::ArmVector, N> torques;  // N m (N for slides), per arm
  DesiredState desired;
  model::Vector6 F_plus = model::Vector6::Zero();  // Lambda_plus F* + mu_plus + p_L at the COM, world
  typename Types::Stacked f_cmd, m_cmd;            // commanded grasp wrenches, world
  typename Types::Points p_WG;                     // grasp points from the arms' kinematics, world
  typename Types::Points z_WG;                     // grasp frame z axes, world
  typename Types::Tensions tensions;               // N, the member tensions wanted this cycle
  typename Types::InternalMoments moments;         // N m, the internal moments wanted this cycle
  // What the internal force feedback adds to them in the grasp wrenches (zero without feedback).
  typename Types::Tensions tension_correction;
  typename Types::InternalMoments moment_correction;
  PerArm<double, N> grip{};       // N, each gripper's commanded force
  bool internal_feasible = true;  // false: some grasp needs more grip than its gripper has (held at its most)
  // From the wrist sensors (cooperative phase, when sensed): each grasp's wrench (world, about its grasp
  // point) and the internal forces they make.
  bool sensed = false;
  typename Types::Stacked f_sensed, m_sensed;
  typename Types::Tensions tensions_sensed;
  typename Types::InternalMoments moments_sensed;
  PerArm<model::ArmVector, N> disturbance;  // the observer's estimate, taken off the torques (zero when off)
  // A pick and place: the phase this cycle ran in and the arms' share of the object's weight in it.
  TaskPhase phase = TaskPhase::kApproach;
  double load_share = 1.0;
  bool model_ok = true;  // false: an arm was singular or the grasp degenerate this cycle (torques not usable)
};

/// The name of arm i in messages: its model's arm_names entry, else "arm <i+1>".
template <int N>
std::string armName(const ControllerModel<N>& model, int i) {
  return i < static_cast<int>(model.arm_names.size()) ? model.arm_names[i] : "arm " + std::to_string(i + 1);
}

/// Per-thread part: the arms' data, the grasp matrix, the phase and its bookkeeping.
template <int N>
class ControllerData {
 public:
  explicit ControllerData(const ControllerModel<N>& model);

  std::vector<model::RobotData> arms;
  // Each arm's terms at the object COM: J_i, J_i L_i^-T, Lambda_i^-1 factored, Lambda_i^-1 mu_i (Lambda_i
  // itself never formed).
  PerArm<model::ArmShare, N> shares;
  PerArm<Eigen::Vector3d, N> closing_W;  // each hand's closing axis (its pads' normal), world
  PerArm<model::Vector6, N> F_arm;  // Lambda_i F* + mu_i: what arm i spends on itself, at the COM
  grasp::GraspMatrix<N> grasp;
  Mode mode = Mode::kStabilising;
  int still_cycles = 0;            // consecutive cycles with every gripper still
  double cooperative_start = 0.0;  // s, the first cooperative cycle (trajectory time zero)
  PerArm<ArmState, N> last_good;   // last finite measurement, for the safe controller
  model::ArmJacobian J_G;          // scratch: a Jacobian (stabilising phase)
  model::Vector6 twist_filtered = model::Vector6::Zero();  // filtered object twist [v; w], world
  double last_t = -1.0;                                    // s, time of the last cooperative cycle
  model::Vector6 pose_integral = model::Vector6::Zero();   // integral of the pose error [m s; rad s]
  TrajectoryBlend blend;                          // a trajectory change in progress (changeTrajectory)
  PerArm<model::ArmVector, N> posture;            // each arm's posture target (arm joints); empty until known
  PerArm<GraspContact, N> contacts;               // each gripper's contact model (from its arm model's pads)
  InternalForceProblem internal_problem;          // kOptimal: this cycle's problem...
  InternalForceSolution internal_solution;        // ...and its solution, the next cycle's warm start
  PerArm<double, N> grip{};                       // N, the grip force commanded last cycle
  InternalVector feedback_integral;               // integral of the sensed internal force error (N s, N m s)
  PerArm<model::ArmVector, N> disturbance;        // the observer's estimate of each arm's joint disturbance
  PerArm<model::ArmVector, N> sent;               // the torques sent last cycle...
  PerArm<model::ArmVector, N> sent_qd;            // ...and the joint velocities they were computed from
  model::ArmVector posture_scratch, posture_tau;  // scratch: joint vectors
  model::ArmVector bias_z;                         // scratch: L_i^-1 b_i
  TaskState task;                                  // a pick and place's progress
  // The schemes other than the augmented object's hold what they measured on their first cooperative cycle:
  bool scheme_started = false;
  PerArm<Eigen::Isometry3d, N> X_CG_held;  // each grasp frame in the object's COM frame (decentralized)
  PerArm<Eigen::Isometry3d, N> X_LG_held;  // each grasp frame in the leader's (leader_follower)
  PerArm<Eigen::Isometry3d, N> X_GC_held;  // the object's estimated frame in each grasp's (object_impedance)
  PerArm<double, N> spring_rest{};         // m: each grasp's distance to the grasps' centroid (object_impedance)
  PerArm<model::Vector6, N> arm_integral;  // each arm's pose-error integral (decentralized, the leader) [m s; rad s]
};

/// The posture torques for arm i of a redundant arm (more arm joints than 6) at its current model state,
/// given its share (J at the object COM, J L^-T) and factored Lambda^-1: N^T A (posture acceleration), with
/// zero on the fingers. Exposed for tests: the grasp wrench they make is zero.
void postureTorques(const ControllerGains& gains, const model::RobotModel& robot, const model::RobotData& arm,
                    const model::ArmShare& share, const model::Cholesky6& LambdaInv,
                    const model::ArmVector& posture, model::ArmVector& scratch, model::ArmVector& tau);

/// Runs one control cycle: updates the arm models from `in`, computes the torques of the current mode, and
/// moves from stabilising to cooperative when the grasp is still (a pick and place: advances its phase).
/// Allocates nothing, except in the cycle a pick and place's phase begins a move (its path, once).
template <int N>
void step(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
          const Setpoint<N>& setpoint, ControlOutput<N>& out);

/// Latches the safe controller (the safety monitor calls this) and overwrites out.torques with safe torques
/// for the measurement `in` (or the last finite one, where `in` is not finite).
template <int N>
void latchSafe(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
               ControlOutput<N>& out);

/// Changes the trajectory while running, without a jump: for `blend_time` seconds from `t` the desired state
/// goes smoothly from the old trajectory to `next`. A new trajectory type starts its own clock at t; the same
/// type with new parameters keeps the clock (an amplitude change keeps the phase). Before the cooperative
/// phase the change is simply made.
template <int N>
void changeTrajectory(ControllerData<N>& data, Setpoint<N>& setpoint, const TrajectoryConfig& next, double t,
                      double blend_time = 1.0);

extern template class ControllerData<2>;
extern template void step<2>(const ControllerModel<2>&, ControllerData<2>&, const Measurement<2>&,
                             const Setpoint<2>&, ControlOutput<2>&);
extern template void changeTrajectory<2>(ControllerData<2>&, Setpoint<2>&, const TrajectoryConfig&, double,
                                         double);
extern template void latchSafe<2>(const ControllerModel<2>&, ControllerData<2>&, const Measurement<2>&,
                                  ControlOutput<2>&);

extern template class ControllerData<kAnyArms>;
extern template void step<kAnyArms>(const ControllerModel<kAnyArms>&, ControllerData<kAnyArms>&,
                                    const Measurement<kAnyArms>&, const Setpoint<kAnyArms>&,
                                    ControlOutput<kAnyArms>&);
extern template void changeTrajectory<kAnyArms>(ControllerData<kAnyArms>&, Setpoint<kAnyArms>&,
                                                const TrajectoryConfig&, double, double);
extern template void latchSafe<kAnyArms>(const ControllerModel<kAnyArms>&, ControllerData<kAnyArms>&,
                                         const Measurement<kAnyArms>&, ControlOutput<kAnyArms>&);

}  // namespace coopmanip::control
