#include "io/run_summary.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

namespace coopmanip::io {

void RunSummary::describeCell(const sim::LoopModel& model, const sim::LoopData& data) {
  arms_ = static_cast<int>(model.world.arms.size());
  arm_names_.clear();
  for (const sim::ArmIndex& arm : model.world.arms) arm_names_.push_back(arm.prefix);
  const auto& members = data.sensing.members();
  members_ = static_cast<int>(members.cols());
  member_pairs_.clear();
  for (int k = 0; k < members_; ++k) member_pairs_.push_back({members(0, k) + 1, members(1, k) + 1});
  std::vector<int> arm_dof;
  for (int i = 0; i < arms_; ++i) {
    robots_[i] = &model.controller.arms[i];
    arm_dof.push_back(robots_[i]->armDof());
  }
  try {
    mobility_ = grasp::mobility(arm_dof);
  } catch (const grasp::GraspError&) {  // an arm of fewer than 6 joints: no count
    mobility_.reset();
  }
}

void RunSummary::add(const sim::Sample& s) {
  ++steps_;
  dt_ = steps_ > 1 ? s.t - last_t_ : dt_;
  last_t_ = s.t;
  for (int k = 0; k < members_ && k < s.tension_cmd.size(); ++k) tension_cmd_[k] = s.tension_cmd[k];
  if (s.mode != control::Mode::kCooperative) return;
  if (coop_start_ < 0.0) coop_start_ = s.t;
  if (s.t < coop_start_ + settle_s_) return;
  ++n_;
  const double err = (s.desired.p - s.object.p_WC).norm();
  sq_sum_ += err * err;
  max_err_ = std::max(max_err_, err);
  const double angle = s.desired.q_WO.angularDistance(s.object.q_WO.normalized()) * 180.0 / std::numbers::pi;
  max_angle_ = std::max(max_angle_, angle);
  for (int k = 0; k < members_ && k < s.tension_meas.size(); ++k) {
    const double delta = s.tension_meas[k] - t_mean_[k];  // Welford
    t_mean_[k] += delta / static_cast<double>(n_);
    t_m2_[k] += delta * (s.tension_meas[k] - t_mean_[k]);
    if (k < s.tension_cmd.size())
      t_error_max_[k] = std::max(t_error_max_[k], std::abs(s.tension_meas[k] - s.tension_cmd[k]));
  }
  if (s.moments_meas.size() > 0) moment_max_ = std::max(moment_max_, s.moments_meas.cwiseAbs().maxCoeff());
  const Eigen::Matrix3d R_WO = s.object.q_WO.normalized().toRotationMatrix();
  for (int i = 0; i < arms_; ++i) {
    friction_max_ = std::max(friction_max_, s.grasp[i].friction_use);
    const Eigen::Vector3d p_OG = R_WO.transpose() * (s.grasp[i].p_WG - s.object.p_WC);
    if (!slip_ref_set_) slip_ref_[i] = p_OG;
    slip_max_ = std::max(slip_max_, (p_OG - slip_ref_[i]).norm());
  }
  slip_ref_set_ = true;
  for (int i = 0; i < arms_; ++i) {
    const model::RobotModel* robot = robots_[i];
    if (!robot) continue;
    for (int j = 0; j < robot->armDof() && j < s.arms[i].q.size(); ++j)
      margin_min_ = std::min({margin_min_, s.arms[i].q[j] - robot->lowerLimits()[j],
                              robot->upperLimits()[j] - s.arms[i].q[j]});
  }
}

RunSummary::Figures RunSummary::figures() const {
  Figures f;
  f.control_steps = steps_;
  // Sim time is a sum of timesteps: round off its last bits (1 ns) so 10 s reads as 10,
  // not 9.999999999999897.
  f.duration_s = steps_ > 0 ? std::round((last_t_ + dt_) * 1e9) / 1e9 : 0.0;
  f.cooperative_start_s = coop_start_;
  f.window_steps = n_;
  f.tension_cmd_N = tension_cmd_[0];
  if (n_ > 0) {
    for (int k = 0; k < members_; ++k)
      f.tension_error_max_N = std::max(f.tension_error_max_N, t_error_max_[k]);
    f.tracking_rms_m = std::sqrt(sq_sum_ / static_cast<double>(n_));
    f.tracking_max_m = max_err_;
    f.orientation_max_deg = max_angle_;
    f.tension_meas_mean_N = t_mean_[0];
    f.tension_meas_std_N = n_ > 1 ? std::sqrt(t_m2_[0] / static_cast<double>(n_ - 1)) : 0.0;
    f.internal_moment_meas_max_Nm = moment_max_;
    f.friction_use_max = friction_max_;
    f.grasp_slip_max_m = slip_max_;
    f.joint_limit_margin_min = margin_min_;
  }
  return f;
}

std::string RunSummary::json(double wall_s, const std::string& scenario,
                             const std::string& grasp_type) const {
  const Figures f = figures();
  nlohmann::ordered_json j;
  j["scenario"] = scenario;
  j["grasp_type"] = grasp_type;
  j["arms"] = arm_names_;
  j["members"] = member_pairs_;
  j["duration_s"] = f.duration_s;
  j["control_steps"] = f.control_steps;
  j["wall_s"] = wall_s;
  j["realtime_factor"] = wall_s > 0.0 ? f.duration_s / wall_s : 0.0;
  j["cooperative_start_s"] = f.cooperative_start_s;
  j["window_steps"] = f.window_steps;
  j["tracking_rms_m"] = f.tracking_rms_m;
  j["tracking_max_m"] = f.tracking_max_m;
  j["orientation_max_deg"] = f.orientation_max_deg;
  j["tension_cmd_N"] = f.tension_cmd_N;
  j["tension_meas_mean_N"] = f.tension_meas_mean_N;
  j["tension_meas_std_N"] = f.tension_meas_std_N;
  j["tension_error_max_N"] = f.tension_error_max_N;
  nlohmann::ordered_json members = nlohmann::ordered_json::array();
  for (int k = 0; k < members_; ++k)
    members.push_back({{"member", member_pairs_[k]},
                       {"cmd_N", tension_cmd_[k]},
                       {"meas_mean_N", n_ > 0 ? t_mean_[k] : 0.0},
                       {"meas_std_N", n_ > 1 ? std::sqrt(t_m2_[k] / static_cast<double>(n_ - 1)) : 0.0},
                       {"error_max_N", t_error_max_[k]}});
  j["member_tensions"] = members;
  j["internal_moment_meas_max_Nm"] = f.internal_moment_meas_max_Nm;
  j["friction_use_max"] = f.friction_use_max;
  j["grasp_slip_max_m"] = f.grasp_slip_max_m;
  // null when no arm joint has a range (the PUMAs' turn freely); degrees, as if every joint were a hinge.
  if (std::isfinite(f.joint_limit_margin_min))
    j["joint_limit_margin_min_deg"] = f.joint_limit_margin_min * 180.0 / std::numbers::pi;
  else
    j["joint_limit_margin_min_deg"] = nullptr;
  if (mobility_)
    j["mobility"] = {{"total", mobility_->total},
                     {"object", mobility_->object},
                     {"internal", mobility_->internal},
                     {"redundant", mobility_->redundant},
                     {"redundant_per_arm", mobility_->per_arm}};
  bool dropped = false;
  nlohmann::ordered_json events = nlohmann::ordered_json::array();
  for (const control::SafetyEvent& e : events_) {
    dropped = dropped || e.kind == control::SafetyKind::kDropped;
    events.push_back(
        {{"t", e.t}, {"kind", std::string(control::safetyKindName(e.kind))}, {"message", e.message}});
  }
  j["dropped"] = dropped;
  j["safety_events"] = events;
  return j.dump(2) + "\n";
}

}  // namespace coopmanip::io
