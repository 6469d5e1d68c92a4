#pragma once

// `coopmanip run --redis`: publishes the run's state to Redis keys and takes setpoints from input keys, on a
// thread of its own. The loop hands it frames through a LiveChannel (never waiting); the thread sends the
// newest one with one MSET (frames that came in meanwhile are superseded: keys hold the latest state), polls
// the input keys every 20 ms, checks them like --set, and hands the good ones to the loop. A server that goes
// away is retried with backoff; the run goes on meanwhile.

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "io/live_channel.hpp"
#include "io/scenario.hpp"
#include "redis/redis_client.hpp"

namespace coopmanip::redis {

/// The keys, under a prefix ("coopmanip": "coopmanip::object::position"), per arm under its name
/// ("coopmanip::left::q").
struct Keys {
  Keys(const std::string& prefix, const std::vector<std::string>& arm_names);
  std::string sim_time, mode, phase, position, orientation, desired_position, tension_cmd, tension_meas, moments_cmd,
      moments_meas;
  std::vector<std::string> q, dq, torque;  // per arm, in the cell's order
  // Inputs, in this order: tension, trajectory_type, amplitude, period, pause, push.
  std::vector<std::string> inputs;
  // Multi-process (coopmanip sim / coopmanip control). Sensors, from the simulation: sim_time, q, dq,
  // position, orientation and these; commands, from the controller: these, written together in one MSET.
  std::string linear_velocity, angular_velocity, sim_running;
  std::vector<std::string> grasp_wrench, wrist_wrench, torque_command;  // per arm
  std::string command_time, command_mode, command_desired, command_tension, command_moments;
};

struct BridgeOptions {
  Address address;
  std::string prefix = "coopmanip";
  std::string who = "coopmanip run";  // starts every line the bridge prints
};

/// What the value of input key `input` (Keys::inputs' order: internal tension, trajectory type, amplitude,
/// period, pause, push) asks the loop for, checked against `scenario` as a live setting (which it then holds).
/// Throws RedisError (a value of the wrong kind) or io::InputError (out of range; it names `key` and the field).
io::LiveCommand inputCommand(std::size_t input, const std::string& value, io::Scenario& scenario,
                             const std::string& key);

class RedisBridge {
 public:
  /// Connects (a warning if the server is not there: the run goes on locally and the bridge keeps trying) and
  /// starts the thread.
  RedisBridge(const BridgeOptions& options, io::LiveChannel& channel, const io::Scenario& scenario);
  ~RedisBridge();  // stop()
  RedisBridge(const RedisBridge&) = delete;
  RedisBridge& operator=(const RedisBridge&) = delete;

  /// Publishes what is still queued (if connected) and joins the thread.
  void stop();

  bool connectedAtStart() const { return connected_at_start_; }
  std::uint64_t published() const { return published_; }  // MSETs sent
  std::uint64_t rejected() const { return rejected_; }    // input values refused
  std::uint64_t reconnects() const { return reconnects_; }

 private:
  void run();
  bool publish(const io::LiveFrame& frame);
  // Where the published signals sit in a frame's sample (the channel's schema, found by name once).
  struct Span {
    std::size_t offset = 0, size = 0;
  };
  Span span(const char* signal, int index = -1) const;
  Span time_, mode_, position_, desired_, tension_cmd_, tension_meas_, moments_cmd_, moments_meas_;
  std::vector<Span> torque_;  // per arm
  std::optional<Span> phase_;  // a pick and place's
  void pollInputs();
  void lost();

  BridgeOptions options_;
  Keys keys_;
  io::LiveChannel& channel_;
  io::Scenario scenario_;  // kept in step with the loop's, to check inputs against
  Client client_;
  Backoff backoff_;
  bool connected_at_start_ = false, was_lost_ = false;
  std::vector<std::optional<std::string>> last_inputs_, inputs_;
  std::vector<std::pair<std::string, std::string>> pairs_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> published_{0}, rejected_{0}, reconnects_{0};
  std::thread thread_;
};

}  // namespace coopmanip::redis
