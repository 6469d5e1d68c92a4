#include "io/live_channel.hpp"

#include <algorithm>
#include <limits>
#include <utility>

namespace coopmanip::io {

const std::array<const char*, kSampleColumns>& sampleColumns() {
  static const std::array<const char*, kSampleColumns> names = {"t",
                                                                "mode",
                                                                "x",
                                                                "y",
                                                                "z",
                                                                "x_d",
                                                                "y_d",
                                                                "z_d",
                                                                "tension_cmd",
                                                                "tension_meas",
                                                                "m_cmd_twist",
                                                                "m_cmd_y1",
                                                                "m_cmd_z1",
                                                                "m_cmd_y2",
                                                                "m_cmd_z2",
                                                                "m_meas_twist",
                                                                "m_meas_y1",
                                                                "m_meas_z1",
                                                                "m_meas_y2",
                                                                "m_meas_z2",
                                                                "tau1_1",
                                                                "tau1_2",
                                                                "tau1_3",
                                                                "tau1_4",
                                                                "tau1_5",
                                                                "tau1_6",
                                                                "tau1_7",
                                                                "tau2_1",
                                                                "tau2_2",
                                                                "tau2_3",
                                                                "tau2_4",
                                                                "tau2_5",
                                                                "tau2_6",
                                                                "tau2_7",
                                                                "friction_use1",
                                                                "friction_use2"};
  return names;
}

void fillFrame(const sim::LoopModel& model, const sim::LoopData& data, std::uint32_t segment,
               LiveFrame& out) {
  const sim::Sample& s = data.sample;
  double* v = out.sample.data();
  *v++ = s.t;
  *v++ = static_cast<double>(s.mode);
  for (int k = 0; k < 3; ++k) *v++ = s.object.p_WC[k];
  for (int k = 0; k < 3; ++k) *v++ = s.desired.p[k];
  *v++ = s.tension_cmd[0];
  *v++ = s.tension_meas[0];
  for (int k = 0; k < 5; ++k) *v++ = s.moments_cmd[k];
  for (int k = 0; k < 5; ++k) *v++ = s.moments_meas[k];
  for (int i = 0; i < sim::kArms; ++i)
    for (int k = 0; k < 7; ++k)
      *v++ = k < s.torques[i].size() ? s.torques[i][k] : std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < sim::kArms; ++i) *v++ = s.grasp[i].friction_use;

  const mjModel* m = model.world.mj.get();
  const mjData* d = data.world.mj.get();
  out.bodies = std::min<int>(m->nbody, kMaxBodies);
  for (int b = 0; b < out.bodies; ++b) {
    std::copy_n(d->xpos + 3 * b, 3, out.poses.data() + 7 * b);
    std::copy_n(d->xquat + 4 * b, 4, out.poses.data() + 7 * b + 3);
  }
  for (int i = 0; i < sim::kArms; ++i) {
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
  for (int i = 0; i < sim::kArms; ++i)
    for (int k = 0; k < 7; ++k) {
      const bool has = k < s.arms[i].q.size();
      out.joints[14 * i + k] = has ? s.arms[i].q[k] : std::numeric_limits<double>::quiet_NaN();
      out.joints[14 * i + 7 + k] = has ? s.arms[i].qd[k] : std::numeric_limits<double>::quiet_NaN();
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
