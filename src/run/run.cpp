#include "coopmanip/run/run.hpp"

#include <algorithm>
#include <cmath>

namespace coopmanip::run {

Run::Run(const sim::LoopModel& model, const control::Setpoint<sim::kN>& setpoint, double duration)
    : model_(model), data_(model), total_(std::max(1L, std::lround(duration / model.control_period))) {
  reset(setpoint);
}

void Run::reset(const control::Setpoint<sim::kN>& setpoint) {
  data_.setpoint = setpoint;
  sim::reset(model_, data_);
  cycles_ = 0;
}

const control::SafetyEvent* Run::step() {
  const control::SafetyEvent* event = sim::cycle(model_, data_);
  ++cycles_;
  return event;
}

double Run::time() const { return data_.world.mj->time; }

}  // namespace coopmanip::run
