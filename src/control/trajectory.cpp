#include "coopmanip/control/trajectory.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <utility>

namespace coopmanip::control {

namespace {
constexpr std::array<std::pair<TrajectoryType, std::string_view>, 7> kNames{{
    {TrajectoryType::kSine, "sine"},
    {TrajectoryType::kHold, "hold"},
    {TrajectoryType::kCircleXY, "circle_xy"},
    {TrajectoryType::kCircleYZ, "circle_yz"},
    {TrajectoryType::kPointToPoint, "point_to_point"},
    {TrajectoryType::kWaypoints, "waypoints"},
    {TrajectoryType::kFile, "file"},
}};
}  // namespace

std::string_view trajectoryName(TrajectoryType type) {
  for (const auto& [t, name] : kNames)
    if (t == type) return name;
  return "?";
}

bool parseTrajectoryType(std::string_view name, TrajectoryType& type) {
  for (const auto& [t, n] : kNames)
    if (n == name) {
      type = t;
      return true;
    }
  return false;
}

DesiredState atRest(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  DesiredState d;
  d.p = p;
  d.v.setZero();
  d.a.setZero();
  d.q_WO = q;
  d.w.setZero();
  d.alpha.setZero();
  return d;
}

DesiredState sample(const TrajectoryConfig& c, double t) {
  t = std::max(t, 0.0);
  DesiredState d = atRest(c.center, c.orientation);
  const double w = 2.0 * std::numbers::pi / c.period;  // rad/s
  const double A = c.amplitude;
  const double s = std::sin(w * t), co = std::cos(w * t);
  switch (c.type) {
    case TrajectoryType::kSine:
      d.p.y() += A * s;
      d.v.y() = A * w * co;
      d.a.y() = -A * w * w * s;
      break;
    case TrajectoryType::kHold:
      break;
    case TrajectoryType::kWaypoints:
    case TrajectoryType::kFile:
      if (c.path) c.path->evaluate(t, d);
      break;
    case TrajectoryType::kCircleXY:  // center of the circle at center - A x
      d.p += A * Eigen::Vector3d(co - 1.0, s, 0.0);
      d.v = A * w * Eigen::Vector3d(-s, co, 0.0);
      d.a = -A * w * w * Eigen::Vector3d(co, s, 0.0);
      break;
    case TrajectoryType::kCircleYZ:  // center of the circle at center + A z
      d.p += A * Eigen::Vector3d(0.0, s, 1.0 - co);
      d.v = A * w * Eigen::Vector3d(0.0, co, s);
      d.a = A * w * w * Eigen::Vector3d(0.0, -s, co);
      break;
    case TrajectoryType::kPointToPoint: {
      // Minimum jerk: s(u) = 10u^3 - 15u^4 + 6u^5, u = t / T.
      const double T = c.period;
      const double u = std::min(t / T, 1.0);
      const double sp = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
      const double sd = u < 1.0 ? 30.0 * u * u * (1.0 - u) * (1.0 - u) / T : 0.0;
      const double sdd = u < 1.0 ? 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (T * T) : 0.0;
      const Eigen::Vector3d delta = c.target - c.center;
      d.p = c.center + sp * delta;
      d.v = sd * delta;
      d.a = sdd * delta;
      break;
    }
  }
  return d;
}

DesiredState blend(const DesiredState& from, const DesiredState& to, double elapsed, double T) {
  if (!(T > 0.0) || elapsed >= T) return to;
  if (elapsed <= 0.0) return from;
  // Minimum-jerk weight and its time derivatives.
  const double u = elapsed / T;
  const double s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
  const double sd = 30.0 * u * u * (1.0 - u) * (1.0 - u) / T;
  const double sdd = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (T * T);
  DesiredState d;
  const Eigen::Vector3d dp = to.p - from.p, dv = to.v - from.v;
  d.p = from.p + s * dp;
  d.v = from.v + s * dv + sd * dp;
  d.a = from.a + s * (to.a - from.a) + 2.0 * sd * dv + sdd * dp;
  d.q_WO = from.q_WO.slerp(s, to.q_WO);
  // Angular rate of the slerp itself: sd times the rotation vector between the two orientations (world).
  const Eigen::AngleAxisd rel(to.q_WO * from.q_WO.conjugate());
  const Eigen::Vector3d phi = rel.angle() * rel.axis();
  d.w = from.w + s * (to.w - from.w) + sd * phi;
  d.alpha = from.alpha + s * (to.alpha - from.alpha) + 2.0 * sd * (to.w - from.w) + sdd * phi;
  return d;
}

void TrajectoryBlend::leave(const TrajectoryConfig& current, double clock, double t) {
  if (count == kMaxStages) {  // the oldest stage jumps to the next one's state: only after 8 changes in `duration`
    std::move(stages.begin() + 1, stages.end(), stages.begin());
    --count;
  }
  stages[count++] = {current, clock, since};
  since = t;
}

DesiredState TrajectoryBlend::apply(const DesiredState& current, double t) {
  if (count == 0) return current;
  if (t - since >= duration) {
    count = 0;
    return current;
  }
  // A stage fully blended in makes every older one irrelevant.
  int first = 0;
  for (int i = count - 1; i > 0; --i)
    if (t - stages[i].since >= duration) {
      first = i;
      break;
    }
  if (first > 0) {
    std::move(stages.begin() + first, stages.begin() + count, stages.begin());
    count -= first;
  }
  DesiredState d = sample(stages[0].config, t - stages[0].clock);
  for (int i = 1; i < count; ++i)
    d = blend(d, sample(stages[i].config, t - stages[i].clock), t - stages[i].since, duration);
  return blend(d, current, t - since, duration);
}

}  // namespace coopmanip::control
