#pragma once

// The closed loop of a cell of 2 to 8 arms: the simulated world, the cooperative controller (with its own arm
// models) and the safety monitor, stepped together. One cycle() is one control period: sense, control, check,
// send torques, step the world, measure the grasp wrenches and the internal forces they make.

#include <array>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "coopmanip/control/cooperative_controller.hpp"
#include "coopmanip/control/safety_monitor.hpp"
#include "coopmanip/grasp/grasp_error.hpp"
#include "coopmanip/grasp/grasp_matrix.hpp"
#include "coopmanip/sim/world.hpp"

namespace coopmanip::sim {

/// The controller's size: the arm count comes from the cell, at run time.
inline constexpr int kN = control::kAnyArms;

/// White noise on the wrist force/torque readings (standard deviations; 0: exact), from a fixed seed so that
/// a run repeats exactly.
struct SensorNoise {
  double force = 0.0;   // N
  double torque = 0.0;  // N m
  std::uint64_t seed = 1;
};

struct LoopConfig {
  WorldConfig world;            // the world and its arms: the controller models each arm from its own file
  model::ObjectInertia object;  // the controller's object model (mass overridden by the world's)
  control::ControllerGains gains;
  control::SafetyConfig safety;
  double control_rate = 1000.0;  // Hz; must divide the sim rate (1 / timestep)
  // The virtual linkage's members (0-based pairs of arms, in tension order); empty: the grasp library's
  // defaults. Checked by the grasp matrix (GraspError) when the loop's data is made.
  std::vector<std::array<int, 2>> members;
  // Per arm, the posture target of a redundant arm's joints (rad, m); missing or empty: its initial pose.
  std::vector<model::ArmVector> postures;
  SensorNoise sensor_noise;
  control::PickPlaceTask task;  // carry (the default) or a pick and place
};

/// Const part: the world and the controller's models.
struct LoopModel {
  explicit LoopModel(const LoopConfig& config);

  WorldModel world;
  control::ControllerModel<kN> controller;
  control::SafetyConfig safety;
  SensorNoise sensor_noise;
  int steps_per_cycle = 1;        // sim steps per control cycle
  double control_period = 0.001;  // s
};

/// One control cycle's record: everything the log and the live views show. Per arm and per member, the first
/// arm count (members, internal moments) entries are in use.
struct Sample {
  using Types = grasp::GraspTypes<kN>;
  double t = 0.0;  // s, sim time at the start of the cycle
  control::Mode mode = control::Mode::kStabilising;
  control::TaskPhase phase = control::TaskPhase::kApproach;  // a pick and place's (else unused)
  double load_share = 1.0;  // the arms' share of the object's weight the controller asked (pick and place)
  // N, world: the force every support puts on the object, from the simulator's contacts (a figure of the
  // run, never the controller's).
  Eigen::Vector3d support_force = Eigen::Vector3d::Zero();
  // N, world: the push on the object from outside the cell the last step applied (scripted, or from the page
  // or Redis): a disturbance, never measured by the controller.
  Eigen::Vector3d push_force = Eigen::Vector3d::Zero();
  model::ObjectState object;
  control::DesiredState desired;
  control::PerArm<GraspWrench, kN> grasp;  // measured, world, about each grasp point
  // N, per member (negative: compression); N m. Sized for two arms until a cycle fills them for its cell.
  Types::Tensions tension_cmd = Types::Tensions::Zero(1), tension_meas = Types::Tensions::Zero(1);
  Types::InternalMoments moments_cmd = Types::InternalMoments::Zero(5), moments_meas = moments_cmd;
  // What the controller's wrist sensors made of them this cycle (empty when it sensed none).
  Types::Tensions tension_sensed = Types::Tensions::Zero(0);
  Types::InternalMoments moments_sensed = Types::InternalMoments::Zero(0);
  control::PerArm<model::ArmVector, kN> torques;  // sent this cycle
  control::PerArm<double, kN> grip{};             // N, each gripper's commanded force this cycle
  bool internal_feasible = true;  // false: the optimal internal forces wanted more grip than a gripper has
  control::PerArm<control::ArmState, kN> arms;    // measured
};

/// The member whose measured tension is furthest from its command: the headline member of a cell of more
/// than two arms (0 for two).
int worstMember(const Sample& sample);

/// Of the cell's `arms` grasps, the one with the highest friction use (the nearest to slipping).
int worstGrasp(const Sample& sample, int arms);

/// The loop's members in the sample's tension order, each its two grasps (0-based): those of the layout its
/// sensing starts from (LoopData), as the log, the page and Redis list them.
std::vector<std::array<int, 2>> loopMembers(const LoopModel& model);

/// Each of loopMembers by its two grasps' arms, "left-right", as the page's header names it: for the status
/// line and the video's overlay, made once per run.
std::vector<std::string> memberNames(const LoopModel& model);

/// Per-run part.
struct LoopData {
  explicit LoopData(const LoopModel& model);

  WorldData world;
  control::ControllerData<kN> controller;
  control::SafetyMonitor safety;
  control::Setpoint<kN> setpoint;
  control::Measurement<kN> measurement;
  control::ControlOutput<kN> output;
  std::vector<GraspWrench> wrenches;
  grasp::GraspMatrix<kN> sensing;    // G from the measured grasp points, for the measured internal forces
  std::string_view pending_warning;  // a simulator warning not yet handed to the safety monitor
  std::mt19937_64 noise;             // the wrist sensors' noise (reseeded by reset)
  std::vector<control::SafetyEvent> events;
  Sample sample;
  /// Called on every measurement before the controller sees it (fault injection, sensor models). May be
  /// empty.
  std::function<void(control::Measurement<kN>&)> measurement_hook;
};

/// Puts the world at the initial state and the controller in its stabilising phase.
void reset(const LoopModel& model, LoopData& data);

/// The start of a cycle: the measurement the controller sees (data.measurement), from the world's state.
void sense(const LoopModel& model, LoopData& data);

/// The end of a cycle: sends data.output's torques, steps the world one control period, measures the grasp
/// wrenches and the internal forces they make, and fills data.sample (its commanded values from data.output
/// and data.setpoint). The simulation of a remote controller is sense(), torques from elsewhere, actuate().
void actuate(const LoopModel& model, LoopData& data);

/// One control cycle, sense() + controller + safety monitor + actuate(); data.sample holds its record
/// afterwards. Returns the safety event that latched in it, if any (also appended to data.events). Allocates
/// nothing unless an event latches (or a pick and place's phase begins a move: control::step).
const control::SafetyEvent* cycle(const LoopModel& model, LoopData& data);

}  // namespace coopmanip::sim
