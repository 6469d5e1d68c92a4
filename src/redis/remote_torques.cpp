#include "redis/remote_torques.hpp"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <thread>

namespace coopmanip::redis {

namespace {
using Clock = run::Session::Clock;
Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}
}  // namespace

RemoteTorques::RemoteTorques(KeptConnection& connection, RemoteLink& keys, const io::Scenario& scenario,
                             const sim::LoopModel& model, double watchdog, bool lockstep)
    : connection_(connection), keys_(keys), scenario_(scenario), model_(model), watchdog_(watchdog),
      lockstep_(lockstep), safe_(model.controller) {}


void RemoteTorques::publishSensors(const sim::LoopData& data) {
  sensors_.t = data.measurement.t;
  sensors_.measurement = data.measurement;
  for (std::size_t i = 0; i < model_.world.arms.size(); ++i) sensors_.wrenches[i] = data.sample.grasp[i];
  if (connection_.up() && !connection_.client().set(keys_.sensorPairs(sensors_))) connection_.lost();
}

// The controller's answer to the sensors of time t, or the newest one by the deadline.
void RemoteTorques::awaitCommand(double t, Clock::time_point deadline) {
  Client& client = connection_.client();
  while (client.connected()) {
    if (!client.get(keys_.commandKeys(), values_)) {
      connection_.lost();
      return;
    }
    try {
      if (auto c = keys_.parseCommand(values_); c && (!command_ || c->t > command_->t)) command_ = c;
    } catch (const RedisError& e) {
      if (e.what() != last_rejected_) {  // one line per distinct problem, not one per cycle
        ++rejected_;
        last_rejected_ = e.what();
        sayTo(warn, "rejected a torque command: %s; not applied", e.what());
      }
      return;
    }
    if ((command_ && command_->t >= t) || Clock::now() >= deadline) return;
    std::this_thread::sleep_for(std::chrono::microseconds(20));
  }
}

void RemoteTorques::hold(sim::LoopData& data) {
  const control::Measurement<sim::kN>& in = data.measurement;
  if (!holding_) {
    if (command_)
      sayTo(tell,
          "t = %.3f s: watchdog: the last torque command answers t = %.3f s (%.1f ms old, limit %.1f ms); "
          "holding the arms with the safe controller",
          in.t, command_->t, 1e3 * (in.t - command_->t), 1e3 * watchdog_);
    else
      sayTo(tell, "t = %.3f s: watchdog: no torque command yet; holding the arms with the safe controller", in.t);
  }
  holding_ = true;
  if (safe_.mode == control::Mode::kSafe)
    control::step(model_.controller, safe_, in, data.setpoint, held_);
  else
    control::latchSafe(model_.controller, safe_, in, held_);
  data.output.torques = held_.torques;
  data.output.mode = control::Mode::kSafe;
  data.output.desired = control::sample(scenario_.setpoint.trajectory, 0.0);
  if (command_) data.output.desired.p = command_->desired;
}

void RemoteTorques::answer(run::Session& session) {
  sim::LoopData& data = session.current().data();
  publishSensors(data);
  const double t = data.measurement.t;
  // Until this cycle's time is up, and while the controller is answering, up to 3 ms more (a busy machine;
  // the session's absolute pacing catches up). Then the newest answer. In lockstep, for as long as the
  // controller answers (while the arms are held, only until the cycle's time is up: it may be gone).
  const Clock::time_point due = session.dueAt(t + 0.8 * model_.control_period);
  if (holding_)
    awaitCommand(t, due);
  else
    awaitCommand(t, lockstep_ ? std::max(due, Clock::now() + seconds(kLockstepWait)) : due + seconds(0.003));
  if (!command_ || command_->t < t) ++late_;  // this cycle runs on an older answer (or none)
  if (!(command_ && t - command_->t <= watchdog_ + 1e-9)) return hold(data);
  if (holding_) sayTo(tell, "t = %.3f s: watchdog: fresh torque commands again; applying them", t);
  holding_ = false;
  data.output.torques = command_->torques;
  data.output.mode = command_->mode;
  data.output.desired = control::sample(scenario_.setpoint.trajectory, 0.0);
  data.output.desired.p = command_->desired;
  data.setpoint.internal_tensions = command_->tensions;
  data.setpoint.internal_moments = command_->moments;
}

}  // namespace coopmanip::redis
