#include "coopmanip/run/session.hpp"

#include <thread>

namespace coopmanip::run {

Session::Session(const sim::LoopModel& model, const control::Setpoint<sim::kN>& setpoint, double duration,
                 Pacing pacing)
    : run_(model, setpoint, duration), pacing_(pacing) {
  rebase();
}

Session::Clock::time_point Session::dueAt(double t) const {
  return base_wall_ + std::chrono::duration_cast<Clock::duration>(
                          std::chrono::duration<double>((t - base_sim_) * pacing_.slowdown));
}

void Session::rebase() {
  base_wall_ = Clock::now();
  base_sim_ = run_.time();
  rt_wall_ = base_wall_;
  rt_sim_ = base_sim_;
  next_second_ = base_wall_ + std::chrono::seconds(1);
}

void Session::pause() { paused_ = true; }

void Session::resume() {
  if (paused_) rebase();
  paused_ = false;
}

void Session::setSlowdown(double slowdown) {
  pacing_.slowdown = slowdown;
  rebase();
}

void Session::reset(const control::Setpoint<sim::kN>& setpoint) {
  end();
  earlier_ += run_.time();
  run_.reset(setpoint);
  ++segment_;
  ended_ = false;
  for (Observer* o : observers_) o->restarted(*this);
  rebase();
}

void Session::end() {
  if (ended_) return;
  ended_ = true;
  for (Observer* o : observers_) o->ended(*this);
}

void Session::tick() {
  const Clock::time_point now = Clock::now();
  if (now < next_second_) return;
  next_second_ = now + std::chrono::seconds(1);
  realtime_factor_ = (run_.time() - rt_sim_) / std::chrono::duration<double>(now - rt_wall_).count();
  rt_wall_ = now;
  rt_sim_ = run_.time();
  for (Observer* o : observers_) o->second(*this);
}

void Session::cycle() {
  const control::SafetyEvent* event = nullptr;
  if (torques_) {
    run_.sense();
    torques_->answer(*this);
    run_.actuate();
  } else {
    event = run_.step();
  }
  for (Observer* o : observers_) o->stepped(*this, event);
  if (pacing_.slowdown > 0.0) std::this_thread::sleep_until(dueAt(run_.time()));
  tick();
  if (run_.done()) end();
}

void Session::run(const std::function<bool()>& interrupted) {
  const auto asked_to_stop = [&] { return stopped_ || (interrupted && interrupted()); };
  if (!started_) {
    started_ = true;
    rebase();
    for (Observer* o : observers_) o->started(*this);
  }
  while (!asked_to_stop()) {
    for (Commander* c : commanders_) {
      if (asked_to_stop()) break;
      c->apply(*this);
    }
    if (asked_to_stop()) break;
    if (paused_ || ended_) {
      if (ended_ && !pacing_.stay_when_done) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }
    cycle();
  }
  stopped_ = true;
  end();
}

void Session::advance(long n) {
  if (!started_) {
    started_ = true;
    rebase();
    for (Observer* o : observers_) o->started(*this);
  }
  for (long i = 0; i < n; ++i) cycle();
}

}  // namespace coopmanip::run
