#pragma once

// The controller of a cell against Redis keys, as against real robots (`coopmanip control`): it reads the
// sensor keys, steps the cooperative controller and its safety monitor on each new sensor message, and
// writes the torque command. A sim time that goes back is a new run: the controller starts over. Sensor data
// that stops moving for longer than the stale limit is said once; nothing is commanded until it moves.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coopmanip/sim/closed_loop.hpp"
#include "io/scenario.hpp"
#include "redis/kept_connection.hpp"
#include "redis/remote_link.hpp"

namespace coopmanip::redis {

class RemoteController {
 public:
  using Clock = std::chrono::steady_clock;

  /// `stale`: s of wall time without a new sensor message before it is said.
  RemoteController(KeptConnection& connection, RemoteLink& keys, const io::Scenario& scenario,
                   const sim::LoopModel& model, double stale);

  /// Lines for the terminal: `tell` (a new run, stale data, safety, mode changes), `warn` (a rejected
  /// sensor message). May be empty.
  std::function<void(const std::string&)> tell, warn;

  /// Answers the newest sensor message, if there is a new one; otherwise waits a little. False once the
  /// simulation has said it finished.
  bool poll();

  std::uint64_t commanded() const { return commanded_; }
  std::uint64_t rejected() const { return rejected_; }  // sensor messages
  int events() const { return events_; }                // safety events latched

 private:
  bool simulationFinished();
  std::optional<SensorMessage> readSensors();
  void answer(const SensorMessage& sensors);
  void restart();

  KeptConnection& connection_;
  RemoteLink& keys_;
  const sim::LoopModel& model_;
  double stale_limit_;
  std::unique_ptr<control::ControllerData<sim::kN>> controller_;
  std::unique_ptr<control::SafetyMonitor> safety_;
  control::Setpoint<sim::kN> setpoint_;
  control::ControlOutput<sim::kN> out_;
  CommandMessage command_;
  std::vector<std::optional<std::string>> values_, running_;
  double last_t_ = -1.0;
  Clock::time_point last_fresh_, next_check_;
  bool stale_ = false, seen_running_ = false;
  std::uint64_t rejected_ = 0, commanded_ = 0;
  std::string last_rejected_;
  control::Mode mode_ = control::Mode::kStabilising;
  int events_ = 0;
};

}  // namespace coopmanip::redis
