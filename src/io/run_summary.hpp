#pragma once

// summary.json of a run: the figures that say whether it tracked, held the grasp and kept the internal
// forces, accumulated cycle by cycle (no history kept).

#include <nlohmann/json_fwd.hpp>

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "coopmanip/control/safety_monitor.hpp"
#include "coopmanip/grasp/mobility.hpp"
#include "coopmanip/sim/closed_loop.hpp"
#include "io/task_summary.hpp"

namespace coopmanip::io {

class RunSummary {
 public:
  /// `settle_s`: how long after the cooperative phase starts the tracking and force figures begin (1 s).
  explicit RunSummary(double settle_s = 1.0) : settle_s_(settle_s) {}

  /// Names the cell's arms and members (from its loop) for summary.json and takes their count; without it,
  /// two arms named robot1, robot2 and their one member.
  void describeCell(const sim::LoopModel& model, const sim::LoopData& data);

  /// Adds one cycle. Allocates nothing.
  void add(const sim::Sample& sample);

  /// Records a latched safety event.
  void addEvent(const control::SafetyEvent& event) { events_.push_back(event); }

  /// Figures over a stretch of the cooperative phase.
  struct PhaseFigures {
    long steps = 0;          // cycles they are over (0: none, and every figure below is 0)
    double start_s = -1.0;   // its first cycle (-1: none)
    double tracking_rms_m = 0.0, tracking_max_m = 0.0, orientation_rms_deg = 0.0, orientation_max_deg = 0.0;
    double tension_meas_mean_N = 0.0, tension_meas_std_N = 0.0;  // the headline member's
    int tension_member = 0;  // the headline member (0-based): the one furthest from its command
    double tension_error_max_N = 0.0;  // the largest |measured - commanded| of any member in any cycle
    double tension_error_rms_N = 0.0;  // RMS over cycles and members of measured - commanded
    double tension_meas_rms_N = 0.0;   // RMS over cycles and members of the measured tension (against zero)
    double internal_moment_meas_max_Nm = 0.0;
    double friction_use_max = 0.0;
    long friction_over_margin_steps = 0;  // cycles in which some grasp's friction use passed the margin
    double grasp_slip_max_m = 0.0;        // how far a grasp point slid on the object, across its squeeze
  };

  struct Figures {
    double duration_s = 0.0;
    long control_steps = 0;
    double cooperative_start_s = -1.0;  // -1: never cooperative
    long window_steps = 0;              // cycles the figures below are over
    double tracking_rms_m = 0.0, tracking_max_m = 0.0, orientation_rms_deg = 0.0, orientation_max_deg = 0.0;
    double tension_cmd_N = 0.0, tension_meas_mean_N = 0.0, tension_meas_std_N = 0.0;  // the headline member's
    int tension_member = 0;  // the headline member (0-based): the one furthest from its command (RMS)
    double tension_error_max_N = 0.0;  // the largest |measured - commanded| of any member in any cycle
    double tension_error_rms_N = 0.0;  // RMS over cycles and members of measured - commanded
    double tension_meas_rms_N = 0.0;   // RMS over cycles and members of the measured tension (against zero)
    double internal_moment_meas_max_Nm = 0.0;
    double friction_use_max = 0.0;
    long friction_over_margin_steps = 0;
    // The largest arm-joint torque sent (N m; N for slides) and the largest share of its joint's limit.
    double joint_torque_max_Nm = 0.0, joint_torque_max_ratio = 0.0;
    double grasp_slip_max_m = 0.0;  // how far a grasp point slid on the object, across its squeeze
    // The closest any arm joint with a range came to its limit (deg; m for slides); infinity: no ranges.
    double joint_limit_margin_min = std::numeric_limits<double>::infinity();
    // The same figures over the whole cooperative phase, from its first cycle (the ones above are over the
    // window after its first settle_s).
    PhaseFigures whole;
    double friction_margin = 0.7;  // what friction_over_margin_steps counts against
  };
  Figures figures() const;

  const std::vector<control::SafetyEvent>& events() const { return events_; }

  /// A pick and place's figures (describeCell's cell), else null.
  const TaskSummary* task() const { return task_ && task_->active() ? &*task_ : nullptr; }

  /// The cell's DOF count (from describeCell); none when an arm has fewer than 6 joints.
  const std::optional<grasp::Mobility>& mobility() const { return mobility_; }
  /// The virtual linkage's members, 1-based arm pairs, in tension order.
  const std::vector<std::array<int, 2>>& memberPairs() const { return member_pairs_; }

  /// The JSON text of summary.json; `extra` fields (wall time, scenario, ...) are added by the caller.
  std::string json(double wall_s, const std::string& scenario, const std::string& grasp_type) const;

 private:
  /// summary.json's member_tensions: per member its command and the window's figures (null outside it).
  nlohmann::ordered_json memberTensionsJson(bool window) const;
  static constexpr int kMaxMembers = grasp::memberCount(sim::kMaxArms);

  /// One stretch's running figures (no history kept).
  struct Phase {
    long n = 0;
    double start = -1.0;
    double sq_sum = 0.0, max_err = 0.0, angle_sq_sum = 0.0, max_angle = 0.0, t_err_sq = 0.0, t_sq = 0.0;
    std::array<double, kMaxMembers> t_mean{}, t_m2{};  // per member (Welford)
    std::array<double, kMaxMembers> t_error_max{};     // per member, |meas - cmd|
    std::array<double, kMaxMembers> t_err_sq_k{};      // per member, sum of (meas - cmd)^2
    // The headline member: the one whose tension is furthest from its command (largest RMS error).
    int worstMember(int members) const;
    double moment_max = 0.0, friction_max = 0.0, slip_max = 0.0;
    long over_margin = 0;
    std::array<Eigen::Vector3d, sim::kMaxArms> slip_ref{};   // grasp points in object axes at its start
    std::array<Eigen::Vector3d, sim::kMaxArms> slip_axis{};  // their squeeze axes then, object axes
    void add(const sim::Sample& s, int arms, int members, double margin);
    PhaseFigures figures(int members) const;
  };

  double settle_s_;
  long steps_ = 0;
  double last_t_ = 0.0, dt_ = 0.0;
  double coop_start_ = -1.0;
  int arms_ = 2, members_ = 1;
  double margin_ = 0.7;
  std::vector<std::string> arm_names_;  // describeCell's; without it "arm 1", "arm 2", ...
  std::vector<std::array<int, 2>> member_pairs_{{1, 2}};  // 1-based
  std::array<double, kMaxMembers> tension_cmd_{};
  // The stick (friction grasp): per grasp, the cycles it stuck and the times it let go, over the whole run.
  std::array<long, sim::kMaxArms> stuck_cycles_{}, stick_releases_{};
  std::array<bool, sim::kMaxArms> was_stuck_{};
  Phase window_, whole_;
  std::string internal_forces_ = "fixed";
  std::string scheme_ = "augmented_object", load_distribution_ = "virtual_linkage";
  double torque_max_ = 0.0, torque_ratio_max_ = 0.0;  // the window's
  std::vector<control::SafetyEvent> events_;
  std::array<const model::RobotModel*, sim::kMaxArms> robots_{};  // the controller's arm models, for ranges
  double margin_min_ = std::numeric_limits<double>::infinity();   // rad (m)
  std::optional<grasp::Mobility> mobility_;  // none when an arm has fewer than 6 joints
  std::optional<TaskSummary> task_;          // describeCell's
};

}  // namespace coopmanip::io
