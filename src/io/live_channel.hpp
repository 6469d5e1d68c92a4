#pragma once

// What passes between the simulation loop and a front end on its own thread (the web server, the Redis
// bridge), in both directions, without the loop ever waiting: frames go out through a bounded lock-free queue
// (full: the frame is dropped and counted), commands come in through another one that the loop polls once per
// cycle. Strings that change rarely (the safety message, the log's path) sit behind a mutex the loop takes
// only when they change.

#include <array>
#include <atomic>
#include <boost/lockfree/spsc_queue.hpp>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "coopmanip/sim/closed_loop.hpp"
#include "io/signal_schema.hpp"

namespace coopmanip::io {

/// The signals a live frame's sample carries (what the page plots and Redis publishes), by name: time, mode,
/// the object's and the desired position, every member's tension and the internal moments (commanded and
/// measured), every arm's torques, every grasp's friction use.
const std::vector<std::string>& liveSignalNames();

/// The widest live sample: eight arms of model::kMaxArmDof joints (torques), friction use and grip force each,
/// and a pick and place's phase.
inline constexpr int kMaxLiveColumns = 9 + 2 * grasp::memberCount(control::kMaxArms) +
                                       2 * grasp::internalMomentCount(control::kMaxArms) +
                                       control::kMaxArms * (model::kMaxArmDof + 2);
/// The most bodies a frame carries: eight arms of up to 18 bodies each (a Panda with its hand and fingers has
/// 10), their mounts, the object and the world. A cell with more is refused when its channel is made.
inline constexpr int kMaxBodies = 8 * 19 + 2;

/// One snapshot of the loop: a plot sample and the pose of every body and grasp frame.
struct LiveFrame {
  // The live schema's columns (LiveChannel::schema()), in order.
  std::array<double, kMaxLiveColumns> sample{};
  int bodies = 0;
  std::array<double, 7 * kMaxBodies> poses{};  // per body: position (m, world), quaternion w x y z
  // Per grasp (the cell's arm count in use): point (3, m), frame axes as a row-major rotation (9), measured
  // force (3, N) and moment (3, N m) on the object, world.
  std::array<double, 18 * control::kMaxArms> grasps{};
  std::array<double, 4> q_WO{};  // object orientation, w x y z
  // Per arm i from kJointStride * i: its joints' measured q (rad, m) then qdot (rad/s, m/s), as many of each
  // as the arm has joints (arm joints, then its gripper's).
  static constexpr int kJointStride = 2 * model::kMaxArmDof;
  std::array<double, kJointStride * control::kMaxArms> joints{};
  std::uint32_t segment = 0;  // counts resets: frames of an older segment are stale
};

/// A command from a page, already validated by the server.
struct LiveCommand {
  enum class Kind : std::uint8_t { kSet, kPause, kResume, kReset, kSlowdown, kPush };
  Kind kind = Kind::kSet;
  double number = 0.0;                 // kSlowdown: the slowdown; kPush: how long the push lasts (s, or infinity)
  std::array<double, 3> force{};       // kPush: N, world, at the object's COM (zero: no push)
  std::array<char, 512> assignment{};  // kSet: "path=value", NUL-terminated
};

class LiveChannel {
 public:
  /// A channel for the cell of this (whole) schema: its frames carry liveSignalNames() of it (and a pick and
  /// place's task.phase).
  /// `bodies`: the cell's body count (its world model's nbody); more than kMaxBodies throws
  /// std::invalid_argument, so that no frame leaves a body out.
  explicit LiveChannel(const SignalSchema& cell, int bodies = 0);

  static constexpr std::size_t kFrameQueue = 512;  // ~5 s of frames at 100 Hz of sim time
  static constexpr std::size_t kCommandQueue = 64;

  // --- Either side, fixed at construction. -----------------------------------------------------------------
  /// What a frame's sample holds, column by column: consumers find a signal by name here.
  const SignalSchema& schema() const { return live_; }
  int arms() const { return static_cast<int>(live_.armNames().size()); }

  // --- Loop side (one thread). -----------------------------------------------------------------------------
  /// Fills a frame from the loop's state after a cycle. Allocates nothing.
  void fill(const sim::LoopModel& model, const sim::LoopData& data, std::uint32_t segment, LiveFrame& out);
  /// Hands a frame to the server; never blocks. False (and counted) when the server is that far behind.
  bool publish(const LiveFrame& frame);
  /// Takes the next command, if any; never blocks.
  bool poll(LiveCommand& command) { return commands_.pop(command); }
  void setSafety(const std::string& message);
  void setLogPath(const std::string& path);
  /// Records a setting the loop applied (from any source), so the front end shows what is in force. Only on
  /// a command, never in a plain cycle.
  void noteApplied(const std::string& assignment);

  // --- Server side (one thread). ---------------------------------------------------------------------------
  bool take(LiveFrame& frame) { return frames_.pop(frame); }
  /// False when the loop's command queue is full (the page is told to retry).
  bool send(const LiveCommand& command) { return commands_.push(command); }
  std::string safety() const;
  std::string logPath() const;
  /// The settings applied since the last call, oldest first.
  std::vector<std::string> takeApplied();

  // --- Either side. ----------------------------------------------------------------------------------------
  std::atomic<double> sim_time{0.0};         // s
  std::atomic<double> realtime_factor{0.0};  // over the last second of wall time
  std::atomic<int> mode{0};                  // control::Mode
  std::atomic<double> slowdown{1.0};
  std::atomic<bool> paused{false}, finished{false};
  std::atomic<std::uint32_t> segment{0};
  std::atomic<std::uint64_t> frames_dropped{0};  // by the loop: the queue was full

 private:
  SignalSchema cell_;
  std::vector<int> source_;  // per live column, its column in cell_ (filled by live_'s initialiser)
  SignalSchema live_;
  std::vector<double> row_;  // one row of cell_ (loop side)
  boost::lockfree::spsc_queue<LiveFrame, boost::lockfree::capacity<kFrameQueue>> frames_;
  boost::lockfree::spsc_queue<LiveCommand, boost::lockfree::capacity<kCommandQueue>> commands_;
  mutable std::mutex mutex_;
  std::string safety_, log_path_;
  std::vector<std::string> applied_;
};

}  // namespace coopmanip::io
