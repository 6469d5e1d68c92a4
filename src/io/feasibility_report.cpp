#include "io/feasibility_report.hpp"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>

namespace coopmanip::io {

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

std::string fixed(double v, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}

}  // namespace

sim::FeasibilityReport checkScenario(const Scenario& scenario, const sim::LoopModel& model) {
  const Eigen::Vector3d com = sim::objectMassProperties(scenario.cell.object).com;  // from the main shape's centre
  std::vector<std::optional<Eigen::Isometry3d>> X_CG(scenario.cell.arms.size());
  for (std::size_t i = 0; i < scenario.cell.arms.size(); ++i)
    if (const sim::ObjectGrasp* g = sim::graspOf(scenario.cell.object, scenario.cell.arms[i].name))
      X_CG[i] = Eigen::Translation3d(-com) * g->X_OG;
  sim::FeasibilityOptions options;
  options.duration = checkedSpan(scenario.setpoint.trajectory, scenario.duration);
  return sim::checkFeasibility(model, scenario.setpoint, X_CG, options);
}

double checkedSpan(const control::TrajectoryConfig& trajectory, double duration) {
  using Type = control::TrajectoryType;
  double span = duration;
  switch (trajectory.type) {
    case Type::kSine:
    case Type::kCircleXY:
    case Type::kCircleYZ:
    case Type::kPointToPoint: span = trajectory.period; break;
    case Type::kHold: span = 0.0; break;
    case Type::kWaypoints:
    case Type::kFile: span = trajectory.path ? trajectory.path->endTime() : 0.0; break;
  }
  return std::min(duration, span);
}

std::string verdictLine(const sim::FeasibilityReport& report, const sim::LoopModel& model, double duration) {
  if (!report.feasible())
    return "not feasible: " + std::to_string(report.failures.size()) +
           (report.failures.size() == 1 ? " problem: " : " problems, the first: ") + report.failures.front().message;
  std::string line = "feasible: " + std::to_string(report.arms.size()) + " arms along " + fixed(duration, 1) +
                     " s at 100 Hz";
  int margin = -1, manip = -1, torque = -1;
  for (int i = 0; i < static_cast<int>(report.arms.size()); ++i) {
    const sim::ArmFeasibility& a = report.arms[i];
    if (a.margin_joint >= 0 && (margin < 0 || a.margin < report.arms[margin].margin)) margin = i;
    if (manip < 0 || a.manipulability < report.arms[manip].manipulability) manip = i;
    if (a.torque_joint >= 0 && (torque < 0 || a.torque_ratio > report.arms[torque].torque_ratio)) torque = i;
  }
  if (margin >= 0) {
    const sim::ArmFeasibility& a = report.arms[margin];
    line += "; least joint-limit margin " + fixed(a.margin * kDegPerRad, 1) + " deg (" +
            control::armName(model.controller, margin) + " joint " + std::to_string(a.margin_joint + 1) + ", t = " +
            fixed(a.margin_t, 2) + " s)";
  }
  if (manip >= 0)
    line += "; least manipulability " + fixed(report.arms[manip].manipulability, 3) + " (" +
            control::armName(model.controller, manip) + ", t = " + fixed(report.arms[manip].manipulability_t, 2) + " s)";
  if (torque >= 0) {
    const sim::ArmFeasibility& a = report.arms[torque];
    line += "; peak torque " + fixed(100.0 * a.torque_ratio, 0) + " % of its limit (" +
            control::armName(model.controller, torque) + " joint " + std::to_string(a.torque_joint + 1) + ", t = " +
            fixed(a.torque_t, 2) + " s)";
  }
  return line;
}

std::string reportJson(const sim::FeasibilityReport& report, const sim::LoopModel& model) {
  nlohmann::ordered_json j;
  j["feasible"] = report.feasible();
  j["samples"] = report.samples;
  nlohmann::ordered_json arms = nlohmann::ordered_json::array();
  const auto orNull = [](bool ok, double v) { return ok ? nlohmann::ordered_json(v) : nlohmann::ordered_json(); };
  for (std::size_t i = 0; i < report.arms.size(); ++i) {
    const sim::ArmFeasibility& a = report.arms[i];
    const bool ranged = a.margin_joint >= 0;
    arms.push_back({{"name", control::armName(model.controller, static_cast<int>(i))},
                    {"margin_deg", orNull(ranged, a.margin * kDegPerRad)},
                    {"margin_joint", orNull(ranged, a.margin_joint + 1)},
                    {"margin_t", orNull(ranged, a.margin_t)},
                    {"manipulability", a.manipulability},
                    {"manipulability_t", a.manipulability_t},
                    {"reach_error_mm", 1e3 * a.reach_error},
                    {"reach_error_deg", a.reach_angle * kDegPerRad},
                    {"reach_t", a.reach_t},
                    {"torque_ratio", a.torque_ratio},
                    {"torque_joint", a.torque_joint + 1},
                    {"torque", a.torque},
                    {"torque_limit", a.torque_limit},
                    {"torque_t", a.torque_t},
                    {"jump_deg", a.jump * kDegPerRad},
                    {"jump_t", a.jump_t}});
  }
  j["arms"] = arms;
  nlohmann::ordered_json failures = nlohmann::ordered_json::array();
  for (const sim::FeasibilityFailure& f : report.failures)
    failures.push_back({{"arm", control::armName(model.controller, f.arm)}, {"t", f.t}, {"message", f.message}});
  j["failures"] = failures;
  return j.dump(2) + "\n";
}

}  // namespace coopmanip::io
