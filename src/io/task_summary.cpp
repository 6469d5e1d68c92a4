#include "io/task_summary.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace coopmanip::io {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kLoad = static_cast<int>(control::TaskPhase::kLoad);
constexpr int kPlace = static_cast<int>(control::TaskPhase::kPlace);
constexpr int kUnload = static_cast<int>(control::TaskPhase::kUnload);
constexpr int kDone = static_cast<int>(control::TaskPhase::kDone);
// How close to the place the object must come to rest for the task to count as placed.
constexpr double kPlacedWithin = 0.01;  // m
constexpr double kPlacedAngle = 5.0;    // deg
}  // namespace

TaskSummary::TaskSummary(const sim::LoopModel& model) {
  const control::PickPlaceTask& task = model.controller.task;
  active_ = task.type == control::TaskType::kPickAndPlace;
  arms_ = static_cast<int>(model.world.arms.size());
  weight_ = model.world.mj->body_subtreemass[model.world.object_body] * model.controller.g_W.norm();
  place_p_ = task.place_p_WC;
  place_q_ = task.place_q_WO;
  start_.fill(kNaN);
  end_.fill(kNaN);
}

void TaskSummary::add(const sim::Sample& s) {
  if (!active_) return;
  dt_ = s.t - last_t_;
  last_t_ = s.t;
  const int k = static_cast<int>(s.phase);
  if (k != phase_) {
    if (phase_ >= 0) end_[phase_] = s.t;
    if (std::isnan(start_[k])) start_[k] = s.t;
    phase_ = k;
  }
  ++cycles_[k];
  // The internal forces' error where the cooperative controller holds the object.
  if (s.mode == control::Mode::kCooperative) {
    for (int m = 0; m < s.tension_meas.size() && m < s.tension_cmd.size(); ++m) {
      const double e = s.tension_meas[m] - s.tension_cmd[m];
      err_sq_[k] += e * e;
      err_max_[k] = std::max(err_max_[k], std::abs(e));
      ++err_n_[k];
    }
  }
  if (k == kPlace || (k == kUnload && s.t < start_[kUnload] + 0.5))
    touchdown_ = std::max(touchdown_, s.support_force.z());
  if (k == kLoad) {  // the grasp points' slide on the object while its weight moves to the arms
    const Eigen::Matrix3d R_WO = s.object.q_WO.normalized().toRotationMatrix();
    for (int i = 0; i < arms_; ++i) {
      const Eigen::Vector3d p_OG = R_WO.transpose() * (s.grasp[i].p_WG - s.object.p_WC);
      if (cycles_[k] == 1) {
        slip_ref_[i] = p_OG;
        slip_axis_[i] = (R_WO.transpose() * s.grasp[i].z_W).normalized();
      }
      slip_ = std::max(slip_, control::graspSlip(p_OG - slip_ref_[i], slip_axis_[i]));
    }
  }
  p_end_ = s.object.p_WC;
  q_end_ = s.object.q_WO;
  speed_end_ = s.object.v_WC.norm();
}

TaskSummary::Figures TaskSummary::figures(const std::vector<control::SafetyEvent>& events) const {
  Figures f;
  const double end = last_t_ + dt_;
  for (int k = 0; k < control::kTaskPhaseCount; ++k) {
    f.start_s[k] = start_[k];
    f.duration_s[k] = std::isnan(start_[k]) ? kNaN : (std::isnan(end_[k]) ? end : end_[k]) - start_[k];
    f.tension_error_rms_N[k] = err_n_[k] > 0 ? std::sqrt(err_sq_[k] / static_cast<double>(err_n_[k])) : kNaN;
    f.tension_error_max_N[k] = err_n_[k] > 0 ? err_max_[k] : kNaN;
  }
  f.touchdown_force_N = touchdown_;
  f.object_weight_N = weight_;
  f.load_slip_m = slip_;
  f.placement_error_m = (p_end_ - place_p_).norm();
  f.placement_error_deg = q_end_.normalized().angularDistance(place_q_) * 180.0 / std::numbers::pi;
  f.object_speed_end_mps = speed_end_;
  f.last_phase = phase_ >= 0 ? std::string(control::taskPhaseName(static_cast<control::TaskPhase>(phase_))) : "";
  f.success = active_ && phase_ == kDone && events.empty() && f.placement_error_m <= kPlacedWithin &&
              f.placement_error_deg <= kPlacedAngle && speed_end_ < 1e-3;
  return f;
}

nlohmann::ordered_json TaskSummary::json(const std::vector<control::SafetyEvent>& events) const {
  if (!active_) return nullptr;
  const Figures f = figures(events);
  const auto orNull = [](double v) { return std::isnan(v) ? nlohmann::ordered_json() : nlohmann::ordered_json(v); };
  nlohmann::ordered_json j;
  j["success"] = f.success;
  j["last_phase"] = f.last_phase;
  j["placement_error_mm"] = 1e3 * f.placement_error_m;
  j["placement_error_deg"] = f.placement_error_deg;
  j["object_speed_end_mps"] = f.object_speed_end_mps;
  j["touchdown_force_N"] = f.touchdown_force_N;
  j["object_weight_N"] = f.object_weight_N;
  j["load_slip_mm"] = 1e3 * f.load_slip_m;
  nlohmann::ordered_json phases;
  for (int k = 0; k < control::kTaskPhaseCount; ++k) {
    nlohmann::ordered_json p;
    p["start_s"] = orNull(f.start_s[k]);
    p["duration_s"] = orNull(f.duration_s[k]);
    if (control::cooperativePhase(static_cast<control::TaskPhase>(k))) {
      p["tension_error_rms_N"] = orNull(f.tension_error_rms_N[k]);
      p["tension_error_max_N"] = orNull(f.tension_error_max_N[k]);
    }
    phases[std::string(control::taskPhaseName(static_cast<control::TaskPhase>(k)))] = p;
  }
  j["phases"] = phases;
  return j;
}

}  // namespace coopmanip::io
