#pragma once

// A run session: one run of a cell from its start to its end, with what watches it (the record, the live
// page, Redis, video, the terminal), what commands it between cycles (the page, Redis input keys) and its
// pacing (as fast as it goes, or k times slower than real time). `coopmanip run`, `coopmanip sim`, a batch's
// cases, the Python module and the Dask workers all run a cell through a Session; they differ only in the
// observers and commanders they attach.
//
// No I/O and no threads of its own: observers and commanders are called on the caller's thread, between two
// control cycles, in the order they were attached. A paced session sleeps until each cycle's sim time is due.

#include <chrono>
#include <functional>
#include <vector>

#include "coopmanip/run/run.hpp"

namespace coopmanip::run {

class Session;

/// What watches a session. Every hook has a default that does nothing.
class Observer {
 public:
  virtual ~Observer() = default;
  /// Before the first cycle, once the session's clock has started.
  virtual void started(Session&) {}
  /// After each control cycle; `event` is the safety event that latched in it, if any.
  virtual void stepped(Session&, const control::SafetyEvent* event) { (void)event; }
  /// Once a wall-clock second, with the real-time factor of that second (paced or not, not while paused).
  virtual void second(Session&) {}
  /// A stretch of the run ends: its duration reached, a reset (before the run starts over) or a stop.
  /// Called once per stretch.
  virtual void ended(Session&) {}
  /// After a reset: the run is at its initial state again, segment() counts the resets.
  virtual void restarted(Session&) {}
};

/// What commands a session between two cycles (the live page, Redis input keys): it may pause, resume,
/// change the slowdown, reset or stop the session, and change the loop's data (live settings).
class Commander {
 public:
  virtual ~Commander() = default;
  virtual void apply(Session&) = 0;
};

/// Where each cycle's torques come from when not from the loop's own controller (a controller in another
/// process): answer() reads current().data().measurement and fills current().data().output.
class TorqueSource {
 public:
  virtual ~TorqueSource() = default;
  virtual void answer(Session&) = 0;
};

struct Pacing {
  double slowdown = 0.0;  // wall seconds per sim second; 0: as fast as the machine goes
  /// Once the duration is reached, go on taking commands (the live page's Reset) until stopped. Otherwise
  /// the session ends with the run.
  bool stay_when_done = false;
};

class Session {
 public:
  using Clock = std::chrono::steady_clock;

  Session(const sim::LoopModel& model, const control::Setpoint<sim::kN>& setpoint, double duration,
          Pacing pacing = {});

  void observe(Observer& observer) { observers_.push_back(&observer); }
  void takeCommandsFrom(Commander& commander) { commanders_.push_back(&commander); }
  void takeTorquesFrom(TorqueSource& source) { torques_ = &source; }

  /// Runs until the session ends: the run done (unless staying), stop(), or `interrupted` true (a signal,
  /// a study's stop flag; asked between cycles).
  void run(const std::function<bool()>& interrupted = {});
  /// `n` cycles, unpaced and without commands (the Python module's step): past the duration too, a stepped
  /// simulation has no end of its own (observers hear ended() once, when the duration is reached).
  void advance(long n);

  // Commands, between cycles.
  void pause();
  void resume();
  void setSlowdown(double slowdown);  // > 0; the pacing starts over from now
  /// Ends this stretch (observers' ended) and starts the run over with this setpoint (restarted).
  void reset(const control::Setpoint<sim::kN>& setpoint);
  void stop() { stopped_ = true; }

  const Run& current() const { return run_; }
  Run& current() { return run_; }
  const sim::Sample& sample() const { return run_.sample(); }
  bool paused() const { return paused_; }
  bool stopped() const { return stopped_; }
  /// The stretch reached its duration (false again after a reset).
  bool done() const { return ended_ && run_.done(); }
  double slowdown() const { return pacing_.slowdown; }
  int segment() const { return segment_; }  // resets so far
  /// Sim time of the stretches before the last reset (a video's clock goes on over resets).
  double earlier() const { return earlier_; }
  /// Sim seconds per wall second over the last wall second (0 before the first second).
  double realtimeFactor() const { return realtime_factor_; }
  /// When sim time `t` of this stretch is due on the wall clock (paced sessions).
  Clock::time_point dueAt(double t) const;

 private:
  void cycle();
  void end();
  void rebase();
  void tick();

  Run run_;
  Pacing pacing_;
  std::vector<Observer*> observers_;
  std::vector<Commander*> commanders_;
  TorqueSource* torques_ = nullptr;
  bool paused_ = false, stopped_ = false, ended_ = false, started_ = false;
  int segment_ = 0;
  double earlier_ = 0.0;
  // Pacing: sim time t is due at base_wall_ + (t - base_sim_) * slowdown, rebased after a pause, a slowdown
  // change or a reset. The real-time factor is measured from rt_wall_, rt_sim_ each wall second.
  Clock::time_point base_wall_, rt_wall_, next_second_;
  double base_sim_ = 0.0, rt_sim_ = 0.0, realtime_factor_ = 0.0;
};

}  // namespace coopmanip::run
