#include "io/run_summary.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

namespace coopmanip::io {

void RunSummary::describeCell(const sim::LoopModel& model, const sim::LoopData& data) {
  arms_ = static_cast<int>(model.world.arms.size());
  const control::ControllerGains& gains = model.controller.gains;
  internal_forces_ = std::string(control::internalForceModeName(gains.internal_forces));
  scheme_ = std::string(control::schemeName(gains.scheme));
  load_distribution_ = std::string(control::loadDistributionName(gains.load_distribution));
  margin_ = gains.optimiser.margin;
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
  task_.emplace(model);
  try {
    mobility_ = grasp::mobility(arm_dof);
  } catch (const grasp::GraspError&) {  // an arm of fewer than 6 joints: no count
    mobility_.reset();
  }
}

void RunSummary::Phase::add(const sim::Sample& s, int arms, int members, double margin) {
  if (n == 0) start = s.t;
  ++n;
  const double err = (s.desired.p - s.object.p_WC).norm();
  sq_sum += err * err;
  max_err = std::max(max_err, err);
  const double angle = s.desired.q_WO.angularDistance(s.object.q_WO.normalized()) * 180.0 / std::numbers::pi;
  angle_sq_sum += angle * angle;
  max_angle = std::max(max_angle, angle);
  for (int k = 0; k < members && k < s.tension_meas.size(); ++k) {
    const double delta = s.tension_meas[k] - t_mean[k];  // Welford
    t_mean[k] += delta / static_cast<double>(n);
    t_m2[k] += delta * (s.tension_meas[k] - t_mean[k]);
    t_sq += s.tension_meas[k] * s.tension_meas[k];
    if (k < s.tension_cmd.size()) {
      const double e = s.tension_meas[k] - s.tension_cmd[k];
      t_error_max[k] = std::max(t_error_max[k], std::abs(e));
      t_err_sq += e * e;
      t_err_sq_k[k] += e * e;
    }
  }
  if (s.moments_meas.size() > 0) moment_max = std::max(moment_max, s.moments_meas.cwiseAbs().maxCoeff());
  const Eigen::Matrix3d R_WO = s.object.q_WO.normalized().toRotationMatrix();
  double friction = 0.0;
  for (int i = 0; i < arms; ++i) {
    friction = std::max(friction, s.grasp[i].friction_use);
    // Slip: how far the grasp point slid on the object, across its squeeze (as the safety monitor measures it).
    const Eigen::Vector3d p_OG = R_WO.transpose() * (s.grasp[i].p_WG - s.object.p_WC);
    if (n == 1) {
      slip_ref[i] = p_OG;
      slip_axis[i] = (R_WO.transpose() * s.grasp[i].z_W).normalized();
    }
    slip_max = std::max(slip_max, control::graspSlip(p_OG - slip_ref[i], slip_axis[i]));
  }
  friction_max = std::max(friction_max, friction);
  if (friction > margin) ++over_margin;
}

int RunSummary::Phase::worstMember(int members) const {
  int worst = 0;
  for (int k = 1; k < members; ++k)
    if (t_err_sq_k[k] > t_err_sq_k[worst]) worst = k;
  return worst;
}

RunSummary::PhaseFigures RunSummary::Phase::figures(int members) const {
  PhaseFigures f;
  f.steps = n;
  f.start_s = start;
  if (n == 0) return f;
  for (int k = 0; k < members; ++k) f.tension_error_max_N = std::max(f.tension_error_max_N, t_error_max[k]);
  f.tension_error_rms_N = std::sqrt(t_err_sq / static_cast<double>(n * std::max(members, 1)));
  f.tension_meas_rms_N = std::sqrt(t_sq / static_cast<double>(n * std::max(members, 1)));
  f.tracking_rms_m = std::sqrt(sq_sum / static_cast<double>(n));
  f.tracking_max_m = max_err;
  f.orientation_rms_deg = std::sqrt(angle_sq_sum / static_cast<double>(n));
  f.orientation_max_deg = max_angle;
  const int k = f.tension_member = worstMember(members);
  f.tension_meas_mean_N = t_mean[k];
  f.tension_meas_std_N = n > 1 ? std::sqrt(t_m2[k] / static_cast<double>(n - 1)) : 0.0;
  f.internal_moment_meas_max_Nm = moment_max;
  f.friction_use_max = friction_max;
  f.friction_over_margin_steps = over_margin;
  f.grasp_slip_max_m = slip_max;
  return f;
}

void RunSummary::add(const sim::Sample& s) {
  ++steps_;
  dt_ = steps_ > 1 ? s.t - last_t_ : dt_;
  last_t_ = s.t;
  // The command of the cycles that carry (a pick and place's independent arms ask for none).
  if (s.mode != control::Mode::kIndependent)
    for (int k = 0; k < members_ && k < s.tension_cmd.size(); ++k) tension_cmd_[k] = s.tension_cmd[k];
  for (int i = 0; i < arms_; ++i) {
    const bool stuck = s.grasp[i].sticking;
    if (stuck) ++stuck_cycles_[i];
    if (was_stuck_[i] && !stuck) ++stick_releases_[i];
    was_stuck_[i] = stuck;
  }
  if (task_) task_->add(s);
  if (s.mode != control::Mode::kCooperative) return;
  if (coop_start_ < 0.0) coop_start_ = s.t;
  whole_.add(s, arms_, members_, margin_);
  if (s.t < coop_start_ + settle_s_) return;
  window_.add(s, arms_, members_, margin_);
  for (int i = 0; i < arms_; ++i) {
    const model::RobotModel* robot = robots_[i];
    if (!robot) continue;
    for (int j = 0; j < robot->armDof() && j < s.arms[i].q.size(); ++j)
      margin_min_ = std::min({margin_min_, s.arms[i].q[j] - robot->lowerLimits()[j],
                              robot->upperLimits()[j] - s.arms[i].q[j]});
    for (int j = 0; j < robot->armDof() && j < s.torques[i].size(); ++j) {
      const double tau = std::abs(s.torques[i][j]);
      torque_max_ = std::max(torque_max_, tau);
      if (robot->torqueLimits()[j] > 0.0) torque_ratio_max_ = std::max(torque_ratio_max_, tau / robot->torqueLimits()[j]);
    }
  }
}

RunSummary::Figures RunSummary::figures() const {
  Figures f;
  f.control_steps = steps_;
  // Sim time is a sum of timesteps: round off its last bits (1 ns) so 10 s reads as 10,
  // not 9.999999999999897.
  f.duration_s = steps_ > 0 ? std::round((last_t_ + dt_) * 1e9) / 1e9 : 0.0;
  f.cooperative_start_s = coop_start_;
  f.friction_margin = margin_;
  f.whole = whole_.figures(members_);
  const PhaseFigures w = window_.figures(members_);
  f.window_steps = w.steps;
  f.tension_member = w.tension_member;
  f.tension_cmd_N = tension_cmd_[f.tension_member];
  if (w.steps > 0) {
    f.tension_error_max_N = w.tension_error_max_N;
    f.tension_error_rms_N = w.tension_error_rms_N;
    f.tension_meas_rms_N = w.tension_meas_rms_N;
    f.joint_torque_max_Nm = torque_max_;
    f.joint_torque_max_ratio = torque_ratio_max_;
    f.friction_over_margin_steps = w.friction_over_margin_steps;
    f.tracking_rms_m = w.tracking_rms_m;
    f.tracking_max_m = w.tracking_max_m;
    f.orientation_rms_deg = w.orientation_rms_deg;
    f.orientation_max_deg = w.orientation_max_deg;
    f.tension_meas_mean_N = w.tension_meas_mean_N;
    f.tension_meas_std_N = w.tension_meas_std_N;
    f.internal_moment_meas_max_Nm = w.internal_moment_meas_max_Nm;
    f.friction_use_max = w.friction_use_max;
    f.grasp_slip_max_m = w.grasp_slip_max_m;
    f.joint_limit_margin_min = margin_min_;
  }
  return f;
}

namespace {

// One stretch's figures (summary.json's cooperative_phase); null where it has no cycle.
nlohmann::ordered_json phaseJson(const RunSummary::PhaseFigures& w) {
  const bool any = w.steps > 0;
  const auto orNull = [](bool ok, double v) { return ok ? nlohmann::ordered_json(v) : nlohmann::ordered_json(); };
  return {{"start_s", orNull(any, w.start_s)},
          {"steps", w.steps},
          {"tracking_rms_m", orNull(any, w.tracking_rms_m)},
          {"tracking_max_m", orNull(any, w.tracking_max_m)},
          {"orientation_rms_deg", orNull(any, w.orientation_rms_deg)},
          {"orientation_max_deg", orNull(any, w.orientation_max_deg)},
          {"tension_meas_mean_N", orNull(any, w.tension_meas_mean_N)},
          {"tension_meas_std_N", orNull(any, w.tension_meas_std_N)},
          {"tension_error_max_N", orNull(any, w.tension_error_max_N)},
          {"tension_error_rms_N", orNull(any, w.tension_error_rms_N)},
          {"tension_meas_rms_N", orNull(any, w.tension_meas_rms_N)},
          {"internal_moment_meas_max_Nm", orNull(any, w.internal_moment_meas_max_Nm)},
          {"friction_use_max", orNull(any, w.friction_use_max)},
          {"friction_over_margin_steps", w.friction_over_margin_steps},
          {"grasp_slip_max_m", orNull(any, w.grasp_slip_max_m)}};
}

}  // namespace

nlohmann::ordered_json RunSummary::memberTensionsJson(bool window) const {
  const auto orNull = [](bool ok, double v) { return ok ? nlohmann::ordered_json(v) : nlohmann::ordered_json(); };
  nlohmann::ordered_json members = nlohmann::ordered_json::array();
  for (int k = 0; k < members_; ++k)
    members.push_back({{"member", member_pairs_[k]},
                       {"cmd_N", tension_cmd_[k]},
                       {"meas_mean_N", orNull(window, window_.t_mean[k])},
                       {"meas_std_N", orNull(window && window_.n > 1,
                                             std::sqrt(window_.t_m2[k] / static_cast<double>(window_.n - 1)))},
                       {"error_max_N", orNull(window, window_.t_error_max[k])}});
  return members;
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
  j["scheme"] = scheme_;
  j["load_distribution"] = load_distribution_;
  j["internal_forces"] = internal_forces_;
  j["friction_margin"] = margin_;
  // The window: the cooperative phase after its first settle_s (the transient of the grasp taking the load
  // left out). Its figures are null when the run ends before the window starts.
  j["window_start_s"] = f.window_steps > 0 ? nlohmann::ordered_json(window_.start) : nullptr;
  j["window_steps"] = f.window_steps;
  const bool window = f.window_steps > 0;
  auto orNull = [](bool ok, double v) { return ok ? nlohmann::ordered_json(v) : nlohmann::ordered_json(); };
  j["tracking_rms_m"] = orNull(window, f.tracking_rms_m);
  j["tracking_max_m"] = orNull(window, f.tracking_max_m);
  j["orientation_rms_deg"] = orNull(window, f.orientation_rms_deg);
  j["orientation_max_deg"] = orNull(window, f.orientation_max_deg);
  j["tension_member"] = member_pairs_.empty() ? nlohmann::ordered_json(nullptr)
                                              : nlohmann::ordered_json(member_pairs_[f.tension_member]);
  j["tension_cmd_N"] = f.tension_cmd_N;
  j["tension_meas_mean_N"] = orNull(window, f.tension_meas_mean_N);
  j["tension_meas_std_N"] = orNull(window, f.tension_meas_std_N);
  j["tension_error_max_N"] = orNull(window, f.tension_error_max_N);
  j["tension_error_rms_N"] = orNull(window, f.tension_error_rms_N);
  j["tension_meas_rms_N"] = orNull(window, f.tension_meas_rms_N);
  j["member_tensions"] = memberTensionsJson(window);
  j["internal_moment_meas_max_Nm"] = orNull(window, f.internal_moment_meas_max_Nm);
  j["friction_use_max"] = orNull(window, f.friction_use_max);
  j["friction_over_margin_steps"] = window ? nlohmann::ordered_json(f.friction_over_margin_steps) : nullptr;
  j["grasp_slip_max_m"] = orNull(window, f.grasp_slip_max_m);
  j["joint_torque_max_Nm"] = orNull(window, f.joint_torque_max_Nm);
  j["joint_torque_max_ratio"] = orNull(window, f.joint_torque_max_ratio);
  // The stick, per grasp over the whole run: how long it held by static friction and how often it let go.
  nlohmann::ordered_json stick = nlohmann::ordered_json::array();
  for (int i = 0; i < arms_; ++i)
    stick.push_back({{"arm", i < static_cast<int>(arm_names_.size()) ? arm_names_[i] : "arm " + std::to_string(i + 1)},
                     {"stuck_share", steps_ > 0 ? static_cast<double>(stuck_cycles_[i]) / steps_ : 0.0},
                     {"releases", stick_releases_[i]}});
  j["stick"] = stick;
  // The whole cooperative phase, from its first cycle: where a grasp that slips while taking the load shows.
  j["cooperative_phase"] = phaseJson(f.whole);
  // null when no arm joint has a range (the PUMAs' turn freely); degrees, as if every joint were a hinge.
  if (window && std::isfinite(f.joint_limit_margin_min))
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
  if (task()) j["task"] = task_->json(events_);
  return j.dump(2) + "\n";
}

}  // namespace coopmanip::io
