#pragma once

// The simulation and the controller as separate processes (coopmanip sim / coopmanip control), talking
// through Redis keys as the reference framework's pieces do: the simulation writes sensor keys every control
// cycle, the controller answers with command keys. Each side's message is written with one MSET and read with
// one MGET, so it is never seen half-written. Values are checked on reading: garbage is rejected, never used.

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "coopmanip/sim/closed_loop.hpp"
#include "io/signal_schema.hpp"
#include "redis/redis_bridge.hpp"

namespace coopmanip::redis {

/// What the simulation publishes: what the controller would measure on real robots (joints, object, wrist
/// force/torque readings), plus the grasp wrenches.
struct SensorMessage {
  double t = 0.0;  // s, sim time
  control::Measurement<sim::kN> measurement;
  control::PerArm<sim::GraspWrench, sim::kN> wrenches;  // measured, world, about each grasp point
};

/// What the controller answers.
struct CommandMessage {
  double t = 0.0;  // s: the sim time of the sensor message these torques answer
  control::PerArm<model::ArmVector, sim::kN> torques;  // the cell's arm count in use
  control::Mode mode = control::Mode::kStabilising;
  Eigen::Vector3d desired = Eigen::Vector3d::Zero();  // desired object position, world (m)
  // N, commanded: one value for every member, or one per member (a number or a list in the key).
  grasp::GraspTypes<sim::kN>::Tensions tensions = grasp::GraspTypes<sim::kN>::Tensions::Zero(1);
  grasp::GraspTypes<sim::kN>::InternalMoments moments;  // the cell's count (5 for two arms, 3N)
};

class RemoteLink {
 public:
  /// The keys of a cell (its arms' names, joint counts and internal moments: its whole signal schema) under
  /// a prefix.
  RemoteLink(const std::string& prefix, const io::SignalSchema& cell);
  const Keys& keys() const { return keys_; }

  // Simulation side.
  const std::vector<std::pair<std::string, std::string>>& sensorPairs(const SensorMessage& m);
  const std::vector<std::string>& commandKeys() const { return command_keys_; }
  /// Parses an MGET of commandKeys(). nullopt when no controller has written yet; throws RedisError naming
  /// the key for garbage.
  std::optional<CommandMessage> parseCommand(const std::vector<std::optional<std::string>>& values) const;

  // Controller side.
  const std::vector<std::string>& sensorKeys() const { return sensor_keys_; }
  std::optional<SensorMessage> parseSensors(const std::vector<std::optional<std::string>>& values) const;
  const std::vector<std::pair<std::string, std::string>>& commandPairs(const CommandMessage& m);

 private:
  Keys keys_;
  std::vector<int> dofs_;  // per arm: its joints, gripper included
  int members_, moments_;
  std::vector<std::string> sensor_keys_, command_keys_;
  std::vector<std::pair<std::string, std::string>> pairs_;
};

}  // namespace coopmanip::redis
