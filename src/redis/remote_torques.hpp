#pragma once

// The torques of a controller in another process, for a run session (`coopmanip sim`): each cycle the
// sensors go out to Redis's sensor keys and the newest torque command comes back from its command keys. A
// command older than the watchdog allows holds the arms with the loop's safe controller until fresh ones come.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "coopmanip/run/session.hpp"
#include "io/scenario.hpp"
#include "redis/kept_connection.hpp"
#include "redis/remote_link.hpp"

namespace coopmanip::redis {

class RemoteTorques : public run::TorqueSource {
 public:
  /// `watchdog`: s of sim time a command may be older than the cycle it drives. `lockstep`: every cycle waits
  /// for the answer to its own sensors (up to kLockstepWait of wall time), however late, instead of running on
  /// the newest one when its time is up: the run then does not depend on how busy the machine is.
  RemoteTorques(KeptConnection& connection, RemoteLink& keys, const io::Scenario& scenario,
                const sim::LoopModel& model, double watchdog, bool lockstep = false);

  static constexpr double kLockstepWait = 1.0;  // s of wall time

  /// Lines for the terminal: `tell` (the watchdog holding or letting go), `warn` (a command rejected, a
  /// MuJoCo warning). May be empty.
  std::function<void(const std::string&)> tell, warn;

  void answer(run::Session& session) override;

  std::uint64_t late() const { return late_; }          // cycles on an older command than their own (or none)
  std::uint64_t rejected() const { return rejected_; }  // distinct rejected commands

 private:
  void publishSensors(const sim::LoopData& data);
  void awaitCommand(double t, run::Session::Clock::time_point deadline);
  void hold(sim::LoopData& data);

  KeptConnection& connection_;
  RemoteLink& keys_;
  const io::Scenario& scenario_;
  const sim::LoopModel& model_;
  double watchdog_;
  bool lockstep_;
  control::ControllerData<sim::kN> safe_;  // the safe controller, while commands are stale
  control::ControlOutput<sim::kN> held_;
  SensorMessage sensors_;
  std::optional<CommandMessage> command_;
  std::vector<std::optional<std::string>> values_;
  bool holding_ = false;
  std::uint64_t rejected_ = 0, late_ = 0;
  std::string last_rejected_;
};

}  // namespace coopmanip::redis
