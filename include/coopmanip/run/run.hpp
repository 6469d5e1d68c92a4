#pragma once

// One run of a cell: the loop's per-run data, stepped cycle by cycle up to its duration, started over on
// request (the live page's Reset). What `coopmanip run` runs, what a batch runs once per scenario and thread,
// and what the Python module steps. The model is shared and const; a Run owns its data. No I/O: the caller
// records the samples (io::RunRecord writes log.csv and summary.json).

#include <vector>

#include "coopmanip/sim/closed_loop.hpp"

namespace coopmanip::run {

class Run {
 public:
  /// A run of `model` with this setpoint for `duration` s of sim time (at least one control cycle), at its
  /// initial state.
  Run(const sim::LoopModel& model, const control::Setpoint<sim::kN>& setpoint, double duration);

  /// One control cycle; sample() holds its record afterwards. Returns the safety event that latched in it, if
  /// any (also in events()). Allocates nothing unless an event latches (or a pick and place's phase begins a
  /// move: control::step).
  const control::SafetyEvent* step();

  /// A cycle in two halves, for torques from elsewhere (a remote controller): sense() fills
  /// data().measurement; the caller puts the torques in data().output; actuate() sends them, steps the world
  /// one control period and fills sample(). Counts as one cycle.
  void sense() { sim::sense(model_, data_); }
  void actuate() {
    sim::actuate(model_, data_);
    ++cycles_;
  }

  /// Starts over at the initial state with this setpoint; the cycle count and the events start from zero.
  void reset(const control::Setpoint<sim::kN>& setpoint);

  bool done() const { return cycles_ >= total_; }
  long cycles() const { return cycles_; }      // stepped since the start or the last reset
  long totalCycles() const { return total_; }  // the duration's
  double time() const;                         // s, sim time of the world now
  const sim::Sample& sample() const { return data_.sample; }
  const std::vector<control::SafetyEvent>& events() const { return data_.events; }
  const sim::LoopModel& model() const { return model_; }
  /// The loop's data, for what steps it from outside (live settings, fault injection, a remote controller).
  sim::LoopData& data() { return data_; }
  const sim::LoopData& data() const { return data_; }

 private:
  const sim::LoopModel& model_;
  sim::LoopData data_;
  long cycles_ = 0, total_ = 1;
};

}  // namespace coopmanip::run
