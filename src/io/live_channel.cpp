#include "io/live_channel.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace coopmanip::io {

const std::vector<std::string>& liveSignalNames() {
  static const std::vector<std::string> names = {"time",
                                                 "mode",
                                                 "object.position",
                                                 "object.desired_position",
                                                 "member.tension_commanded",
                                                 "member.tension_measured",
                                                 "internal_moments.commanded",
                                                 "internal_moments.measured",
                                                 "arm.torque",
                                                 "grasp.friction_use",
                                                 "grasp.grip_force"};
  return names;
}

namespace {

// The live signals a cell has: a pick and place's adds its phase.
std::vector<std::string> liveSignals(const SignalSchema& cell) {
  std::vector<std::string> names = liveSignalNames();
  if (cell.find("task.phase")) names.push_back("task.phase");
  return names;
}

}  // namespace

LiveChannel::LiveChannel(const SignalSchema& cell, int bodies)
    : cell_(cell), source_(), live_(cell.select(liveSignals(cell), &source_)), row_(cell.width()) {
  if (bodies > kMaxBodies)
    throw std::invalid_argument("the cell has " + std::to_string(bodies) + " bodies; a live frame carries at most " +
                                std::to_string(kMaxBodies));
  if (live_.width() > static_cast<std::size_t>(kMaxLiveColumns))
    throw std::invalid_argument("a live frame carries at most " + std::to_string(kMaxLiveColumns) +
                                " columns; this cell has " + std::to_string(live_.width()));
}

void LiveChannel::fill(const sim::LoopModel& model, const sim::LoopData& data, std::uint32_t segment,
                       LiveFrame& out) {
  const sim::Sample& s = data.sample;
  cell_.fill(s, row_.data());
  for (std::size_t c = 0; c < source_.size(); ++c) out.sample[c] = row_[source_[c]];

  const mjModel* m = model.world.mj.get();
  const mjData* d = data.world.mj.get();
  out.bodies = std::min<int>(m->nbody, kMaxBodies);
  for (int b = 0; b < out.bodies; ++b) {
    std::copy_n(d->xpos + 3 * b, 3, out.poses.data() + 7 * b);
    std::copy_n(d->xquat + 4 * b, 4, out.poses.data() + 7 * b + 3);
  }
  const int n = arms();
  for (int i = 0; i < n; ++i) {
    double* g = out.grasps.data() + 18 * i;
    const int site = model.world.arms[i].grasp_site;
    std::copy_n(d->site_xpos + 3 * site, 3, g);
    std::copy_n(d->site_xmat + 9 * site, 9, g + 3);
    for (int k = 0; k < 3; ++k) {
      g[12 + k] = s.grasp[i].f_W[k];
      g[15 + k] = s.grasp[i].m_W[k];
    }
  }
  out.q_WO = {s.object.q_WO.w(), s.object.q_WO.x(), s.object.q_WO.y(), s.object.q_WO.z()};
  for (int i = 0; i < n; ++i) {
    double* j = out.joints.data() + LiveFrame::kJointStride * i;
    const auto& arm = s.arms[i];
    for (int k = 0; k < arm.q.size(); ++k) {
      j[k] = arm.q[k];
      j[arm.q.size() + k] = arm.qd[k];
    }
  }
  out.segment = segment;
}

bool LiveChannel::publish(const LiveFrame& frame) {
  if (frames_.push(frame)) return true;
  frames_dropped.fetch_add(1, std::memory_order_relaxed);
  return false;
}

void LiveChannel::setSafety(const std::string& message) {
  std::lock_guard lock(mutex_);
  safety_ = message;
}

void LiveChannel::setLogPath(const std::string& path) {
  std::lock_guard lock(mutex_);
  log_path_ = path;
}

void LiveChannel::noteApplied(const std::string& assignment) {
  std::lock_guard lock(mutex_);
  applied_.push_back(assignment);
}

std::vector<std::string> LiveChannel::takeApplied() {
  std::lock_guard lock(mutex_);
  return std::exchange(applied_, {});
}

std::string LiveChannel::safety() const {
  std::lock_guard lock(mutex_);
  return safety_;
}

std::string LiveChannel::logPath() const {
  std::lock_guard lock(mutex_);
  return log_path_;
}

}  // namespace coopmanip::io
