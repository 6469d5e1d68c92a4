#pragma once

// The cooperative controller's cycle as named stages (control::step runs them in this order; each is here so
// a test can call it alone). Frames and signs as in theory.md.
//
//   1. graspFrames          the arm models updated; each grasp's point, squeeze axis and closing axis
//   2. stabilise            (stabilising phase) hold the object up, damp the arms, wait for the grippers
//   3. armTerms             per arm at the object COM: J_i, J_i L_i^-T, Lambda_i^-1 factored, Lambda_i^-1 mu_i
//   4. commandedAcceleration  F* from the desired state and the filtered measured twist (PD + integral)
//   5. objectForce          F_L = Lambda_L F* + mu_L + p_L, F_i = Lambda_i F* + mu_i, their sum F_plus
//   6. chooseInternalForces the member tensions and internal moments, and the grip: fixed or optimal
//   7. senseGrasps          the wrist sensors' grasp wrenches, the slip reflex, the disturbance observer
//   8. commandGraspWrenches the grip's release limit, the sensed-force PI, [f; m] = G^-1 [F_L; t; tau]
//   9. assembleTorques      Gamma_i = J_Ci^T (F_i + the grasp wrench moved to the COM) + g_i, posture, grip
//
// A pick and place (task.hpp) runs two more, in src/control/task.cpp:
//   independentArms  (approach, grasp, release, retreat, done) every grasp site on its own path by
//                    operational-space control, Gamma_i = J_i^T Lambda_i (F*_i + bias_i) + g_i, the grip or
//                    the opening force on the fingers
//   advanceTask      after either mode's torques: the phase's transition, from what this cycle measured
//
// Allocates nothing (a pick and place allocates its next move's path once, when a phase begins).

#include "coopmanip/control/cooperative_controller.hpp"

namespace coopmanip::control {

/// The clock of a cooperative cycle: the time since the last one (0 for the first) and the time the
/// integrators take (one period when the gap is more than two: a stall is not time an error was seen).
struct CycleTime {
  double dt = 0.0, dt_integrate = 0.0;
};

/// Stage 1: updates every arm model from `in` and fills out.p_WG, out.z_WG (the grasp frames' points and
/// squeeze axes) and data.closing_W (each hand's closing axis, world).
template <int N>
void graspFrames(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
                 ControlOutput<N>& out);

/// Stage 2, the stabilising phase: Gamma_i = J_i^T (p_L / N) - A_i k_d qdot_i + g_i with the constant grip;
/// moves to cooperative once every gripper has been still long enough.
template <int N>
void stabilise(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
               const model::OperationalModel& object, const Setpoint<N>& setpoint, ControlOutput<N>& out);

/// Stage 3: each arm's terms at the object COM p_WC (model::armTerms) into data.shares. False when an arm is
/// singular there.
template <int N>
bool armTerms(const ControllerModel<N>& model, ControllerData<N>& data, const Eigen::Vector3d& p_WC);

/// Stage 4: F* = a_d + K_v (v_d - v) + K_p (x_d - x) + K_i integral, v the measured twist low-pass filtered
/// (zero where the measurement is not finite). Advances data.last_t; returns the cycle's clock in `time`.
template <int N>
model::Vector6 commandedAcceleration(const ControllerModel<N>& model, ControllerData<N>& data,
                                     const Measurement<N>& in, bool in_finite, const DesiredState& desired,
                                     CycleTime& time);

/// Stage 5: what each arm spends on itself (data.F_arm) and what the grasps must give the object (returned,
/// F_L); out.F_plus their sum.
template <int N>
model::Vector6 objectForce(ControllerData<N>& data, const model::OperationalModel& object,
                           const model::Vector6& F_star, int arms, ControlOutput<N>& out);

/// Stage 6: out.tensions, out.moments and out.grip, from the setpoint (fixed) or the optimiser (optimal,
/// warm-started from last cycle). data.grasp must hold this cycle's layout.
template <int N>
void chooseInternalForces(const ControllerModel<N>& model, ControllerData<N>& data, const Setpoint<N>& setpoint,
                          const model::Vector6& F_object, ControlOutput<N>& out);

/// Stage 7: when every wrist was read and is finite, each grasp's sensed wrench (out.f_sensed, m_sensed),
/// the internal forces they make, the slip reflex's grip (with internal feedback) and the disturbance
/// observer's update. out.sensed says whether it sensed.
template <int N>
void senseGrasps(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
                 bool in_finite, const model::Vector6& F_star, double dt, ControlOutput<N>& out);

/// Stage 8: the grip's release limit (a grip falls no faster than the release rate, and never past the
/// gripper's most with feedback), the sensed internal force PI (with feedback), and the grasp wrenches
/// out.f_cmd, out.m_cmd = G^-1 [F_object; tensions + correction; moments + correction].
template <int N>
void commandGraspWrenches(const ControllerModel<N>& model, ControllerData<N>& data,
                          const model::Vector6& F_object, double dt_integrate, ControlOutput<N>& out);

/// Stage 9: every arm's torques from its own share, its grasp wrench, its gravity, its posture task
/// (redundant arms) and the disturbance estimate, plus the grip on its fingers.
template <int N>
void assembleTorques(const ControllerModel<N>& model, ControllerData<N>& data, const Eigen::Vector3d& p_WC,
                     ControlOutput<N>& out);

/// The grip force on every finger joint (a hand with mirrored fingers squeezes with each), within the
/// finger's torque limit with its own gravity: a grip at the gripper's most leaves room for the finger's weight.
void addGripperForce(double grip, const model::RobotModel& robot, model::ArmVector& tau);

/// The schemes other than the augmented object's (scheme.hpp, src/control/schemes.cpp), in two stages:
///   schemeWrenches  each arm's terms at its grasp point; on the first cycle the grasp frames held (against
///                   the object's measured COM frame, the leader's grasp frame, the grasps' centroid); the
///                   squeeze asked (out.tensions, from the setpoint), the constant grip, and either each arm's
///                   operational-space torques toward its grasp path with its weight share and the pose loop's
///                   integral on its own pose (decentralized, the leader), a follower's impedance torques, or the object impedance's grasp wrenches
///                   (out.f_cmd, out.m_cmd). data.grasp must hold this cycle's layout.
///   schemeTorques   the object impedance's grasp wrenches through each grasp Jacobian; every arm's gravity,
///                   posture task, disturbance estimate and grip.
template <int N>
void schemeWrenches(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
                    const Setpoint<N>& setpoint, double dt_integrate, ControlOutput<N>& out);
template <int N>
void schemeTorques(const ControllerModel<N>& model, ControllerData<N>& data, ControlOutput<N>& out);

/// The minimum-norm grasp wrenches that make the object wrench W about the grasp matrix's reference point:
/// [f; m] = G^+ W = G^T (G G^T)^-1 W, G the 6 x 6N grasp map (what most multi-arm code distributes a load
/// with). Unlike the virtual linkage's G^-1 [W; 0; 0] it squeezes the object wherever the grasps are not
/// symmetric about the reference. Allocates nothing.
template <int N>
void minimumNormWrenches(const grasp::GraspMatrix<N>& grasp, const model::Vector6& W,
                         typename grasp::GraspTypes<N>::Stacked& f, typename grasp::GraspTypes<N>::Stacked& m);

/// A pick and place's independent phases: every arm's grasp site driven along its own path (data.task's hand
/// paths), the fingers opened or closed as the phase asks; notes whether the hands have arrived and the
/// grippers have stopped (data.task.count).
template <int N>
void independentArms(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
                     ControlOutput<N>& out);

/// A pick and place's desired object state in a cooperative phase (load to unload).
template <int N>
DesiredState taskDesired(const ControllerModel<N>& model, const ControllerData<N>& data, const Measurement<N>& in);

/// A pick and place's bookkeeping after the cycle's torques: the phase's transition (the next cycle's
/// phase, mode, paths and shares), decided by this cycle's measurement and sensed grasp wrenches; out.phase
/// and out.load_share say what this cycle ran. Starts the task on its first cycle.
template <int N>
void advanceTask(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
                 ControlOutput<N>& out);

/// Starts a pick and place on its first measurement: the grasp targets from the object's measured pose and
/// each hand's path to its pre-grasp and in to its grasp.
template <int N>
void startTask(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in);

}  // namespace coopmanip::control
