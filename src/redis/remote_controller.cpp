#include "redis/remote_controller.hpp"

#include <cstdarg>
#include <cstdio>
#include <thread>

namespace coopmanip::redis {

RemoteController::RemoteController(KeptConnection& connection, RemoteLink& keys,
                                   const io::Scenario& scenario, const sim::LoopModel& model, double stale)
    : connection_(connection), keys_(keys), model_(model), stale_limit_(stale), setpoint_(scenario.setpoint),
      running_(1), last_fresh_(Clock::now()), next_check_(Clock::now()) {
  restart();
}


void RemoteController::restart() {
  controller_ = std::make_unique<control::ControllerData<sim::kN>>(model_.controller);
  safety_ = std::make_unique<control::SafetyMonitor>(model_.safety);
  mode_ = control::Mode::kStabilising;
}

// The simulation says when it is done (its running key, read every 50 ms).
bool RemoteController::simulationFinished() {
  if (Clock::now() < next_check_) return false;
  next_check_ = Clock::now() + std::chrono::milliseconds(50);
  const std::string running_key[] = {keys_.keys().sim_running};
  if (!connection_.client().get(running_key, running_)) {
    connection_.lost();
    return false;
  }
  if (running_[0] == "1") seen_running_ = true;
  return seen_running_ && running_[0] == "0";
}

std::optional<SensorMessage> RemoteController::readSensors() {
  if (!connection_.client().get(keys_.sensorKeys(), values_)) {
    connection_.lost();
    return std::nullopt;
  }
  try {
    return keys_.parseSensors(values_);
  } catch (const RedisError& e) {
    if (values_[0] != last_rejected_) {  // once per sensor message
      ++rejected_;
      last_rejected_ = values_[0].value_or("");
      sayTo(warn, "rejected the sensor message of %s = %s: %s; not acting on it", keys_.keys().sim_time.c_str(),
          last_rejected_.c_str(), e.what());
    }
    return std::nullopt;
  }
}

void RemoteController::answer(const SensorMessage& sensors) {
  control::step(model_.controller, *controller_, sensors.measurement, setpoint_, out_);
  if (auto tripped = safety_->check(model_.controller, sensors.measurement, out_, {})) {
    control::latchSafe(model_.controller, *controller_, sensors.measurement, out_);
    ++events_;
    sayTo(tell, "t = %.3f s: safety: %s: %s; latched the safe controller", tripped->t,
        std::string(control::safetyKindName(tripped->kind)).c_str(), tripped->message.c_str());
  }
  if (out_.mode != mode_) {
    mode_ = out_.mode;
    sayTo(tell, "t = %.3f s: mode %s", sensors.t, std::string(control::modeName(mode_)).c_str());
  }
  command_.t = sensors.t;
  command_.torques = out_.torques;
  command_.mode = out_.mode;
  command_.desired = out_.desired.p;
  command_.tensions = setpoint_.internal_tensions;
  command_.moments = setpoint_.internal_moments;
  if (!connection_.client().set(keys_.commandPairs(command_))) connection_.lost();
  ++commanded_;
}

bool RemoteController::poll() {
  if (!connection_.up()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return true;
  }
  if (simulationFinished()) return false;
  const std::optional<SensorMessage> sensors = readSensors();
  const auto now = Clock::now();
  if (!sensors || sensors->t == last_t_) {
    if (!stale_ && last_t_ >= 0.0 && now - last_fresh_ > std::chrono::duration<double>(stale_limit_)) {
      stale_ = true;
      sayTo(tell,
          "the sensor data is stale (sim time stuck at %.3f s for more than %.0f ms); not commanding until it "
          "moves",
          last_t_, 1e3 * stale_limit_);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(20));
    return true;
  }
  if (sensors->t < last_t_) {  // a new simulation run
    sayTo(tell, "sim time went back to %.3f s: a new run; the controller starts over", sensors->t);
    restart();
  }
  if (stale_) sayTo(tell, "fresh sensor data again at t = %.3f s", sensors->t);
  stale_ = false;
  last_t_ = sensors->t;
  last_fresh_ = now;
  answer(*sensors);
  return true;
}

}  // namespace coopmanip::redis
