#pragma once

// summary.json's `task` block for a pick and place: each phase's start and duration, the internal force
// error in the phases that carry the object, the touch-down force, the grasp slip while the load moves to
// the arms, where the object came to rest against task.place, and the verdict. Accumulated cycle by cycle
// (no history kept).

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "coopmanip/control/safety_monitor.hpp"
#include "coopmanip/sim/closed_loop.hpp"

namespace coopmanip::io {

class TaskSummary {
 public:
  /// The task of the loop's controller (a carry: nothing to summarise, json() is null).
  explicit TaskSummary(const sim::LoopModel& model);

  /// Adds one cycle. Allocates nothing.
  void add(const sim::Sample& s);

  struct Figures {
    bool success = false;   // placed, released, retreated, at rest on the place; no safety event
    std::array<double, control::kTaskPhaseCount> start_s, duration_s;  // NaN: never entered
    std::array<double, control::kTaskPhaseCount> tension_error_rms_N, tension_error_max_N;  // NaN: no cycles
    double touchdown_force_N = 0.0;      // the peak vertical force of the supports, from place to unload + 0.5 s
    double object_weight_N = 0.0;
    double load_slip_m = 0.0;            // how far a grasp point slid on the object during load
    double placement_error_m = 0.0, placement_error_deg = 0.0;  // at the end, against task.place
    double object_speed_end_mps = 0.0;   // at the end: at rest below 1 mm/s
    std::string last_phase;
  };
  /// The figures so far; `events`: the run's safety events (any fails the task).
  Figures figures(const std::vector<control::SafetyEvent>& events) const;

  bool active() const { return active_; }
  /// The `task` block (null for a carry).
  nlohmann::ordered_json json(const std::vector<control::SafetyEvent>& events) const;

 private:
  bool active_ = false;
  int arms_ = 0;
  double weight_ = 0.0;
  Eigen::Vector3d place_p_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond place_q_ = Eigen::Quaterniond::Identity();
  int phase_ = -1;
  double last_t_ = 0.0, dt_ = 0.0;
  std::array<double, control::kTaskPhaseCount> start_{}, end_{};
  std::array<long, control::kTaskPhaseCount> cycles_{};
  std::array<double, control::kTaskPhaseCount> err_sq_{}, err_max_{};
  std::array<long, control::kTaskPhaseCount> err_n_{};
  double touchdown_ = 0.0, slip_ = 0.0;
  std::array<Eigen::Vector3d, sim::kMaxArms> slip_ref_{}, slip_axis_{};
  Eigen::Vector3d p_end_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_end_ = Eigen::Quaterniond::Identity();
  double speed_end_ = 0.0;
};

}  // namespace coopmanip::io
