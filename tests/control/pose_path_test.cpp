// Full-pose paths: derivatives against finite differences of the pose (the angular ones through the rotation's
// log), continuity of velocity and acceleration at every waypoint and knot, the waypoints passed exactly, rest
// at the ends, and the inputs refused.

#include "coopmanip/control/pose_path.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "coopmanip/control/trajectory.hpp"

namespace {

using namespace coopmanip::control;

constexpr double kDeg = M_PI / 180.0;

Eigen::Quaterniond rpy(double r, double p, double y) {
  return Eigen::AngleAxisd(y * kDeg, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p * kDeg, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(r * kDeg, Eigen::Vector3d::UnitX());
}

// A tray's task: lift, tilt 20 deg about x, turn 45 deg about z, back.
std::vector<PoseSample> trayWaypoints() {
  return {{0.0, {0, 0, 0.4}, rpy(0, 0, 0)},
          {2.0, {0, 0, 0.5}, rpy(0, 0, 0)},
          {4.0, {0, 0, 0.5}, rpy(20, 0, 0)},
          {6.0, {0.02, 0, 0.5}, rpy(20, 0, 45)},
          {8.0, {0, 0, 0.4}, rpy(0, 0, 0)}};
}

DesiredState at(const PosePath& path, double t) {
  DesiredState d;
  path.evaluate(t, d);
  return d;
}

// Angular velocity (world) from orientations h apart: Log(R(t+h) R(t-h)^T) / 2h.
Eigen::Vector3d rateOf(const PosePath& path, double t, double h) {
  const Eigen::Quaterniond qp = at(path, t + h).q_WO, qm = at(path, t - h).q_WO;
  return logRotation(qp * qm.conjugate()) / (2.0 * h);
}

void expectDerivativesMatch(const PosePath& path, double t) {
  const double h = 1e-5;
  const DesiredState d = at(path, t), dp = at(path, t + h), dm = at(path, t - h);
  EXPECT_LT((d.v - (dp.p - dm.p) / (2 * h)).norm(), 1e-6) << "t = " << t;
  EXPECT_LT((d.a - (dp.v - dm.v) / (2 * h)).norm(), 1e-5) << "t = " << t;
  EXPECT_LT((d.w - rateOf(path, t, h)).norm(), 1e-6) << "t = " << t;
  EXPECT_LT((d.alpha - (dp.w - dm.w) / (2 * h)).norm(), 1e-5) << "t = " << t;
}

TEST(PosePath, WaypointDerivativesMatchFiniteDifferences) {
  const PosePath path = PosePath::throughWaypoints(trayWaypoints());
  for (double t = 0.013; t < 8.0; t += 0.0731) expectDerivativesMatch(path, t);
}

TEST(PosePath, PassesEveryWaypointAtRest) {
  const auto waypoints = trayWaypoints();
  const PosePath path = PosePath::throughWaypoints(waypoints);
  for (const PoseSample& w : waypoints) {
    const DesiredState d = at(path, w.t);
    EXPECT_LT((d.p - w.p_WO).norm(), 1e-12);
    EXPECT_LT(d.q_WO.angularDistance(w.q_WO), 1e-9);
    EXPECT_LT(d.v.norm() + d.a.norm() + d.w.norm() + d.alpha.norm(), 1e-9) << "t = " << w.t;
  }
  // Before the first and after the last: held.
  EXPECT_LT((at(path, -1.0).p - waypoints.front().p_WO).norm(), 1e-12);
  EXPECT_LT(at(path, 20.0).q_WO.angularDistance(waypoints.back().q_WO), 1e-12);
}

TEST(PosePath, WaypointsRotateOnTheShortWayWithoutEulerAngles) {
  // A turn of 170 deg about a tilted axis: every intermediate orientation lies on the one geodesic.
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 3).normalized();
  const Eigen::Quaterniond q0 = rpy(10, -20, 30);
  const Eigen::Quaterniond q1 = q0 * Eigen::Quaterniond(Eigen::AngleAxisd(170 * kDeg, axis));
  const PosePath path = PosePath::throughWaypoints({{0.0, {0, 0, 0}, q0}, {1.0, {0, 0, 0}, q1}});
  for (double t = 0.1; t < 1.0; t += 0.1) {
    const Eigen::Vector3d rel = logRotation(q0.conjugate() * at(path, t).q_WO);
    EXPECT_LT(rel.normalized().cross(axis).norm(), 1e-9) << "t = " << t;
  }
}

TEST(PosePath, SampledSplineDerivativesMatchAndAreContinuousAtKnots) {
  // A CSV at 50 Hz of a tilt and a turn (world y sine, roll and yaw on sines).
  std::vector<PoseSample> samples;
  for (int k = 0; k <= 150; ++k) {
    const double t = 0.02 * k;
    samples.push_back({t, {0.1 * std::sin(t), 0, 0.4 + 0.05 * (1 - std::cos(t))},
                       rpy(20 * std::sin(1.3 * t), 0, 45 * std::sin(0.7 * t))});
  }
  const PosePath path = PosePath::throughSamples(samples);
  for (double t = 0.0013; t < 3.0; t += 0.0371) expectDerivativesMatch(path, t);
  // At a knot the two segments agree in velocity and acceleration.
  for (int k = 3; k < 150; k += 17) {
    const double t = path.startTime() + 0.02 * k, e = 1e-9;
    const DesiredState a = at(path, t - e), b = at(path, t + e);
    EXPECT_LT((a.a - b.a).norm(), 1e-5) << "knot " << k;
    EXPECT_LT((a.alpha - b.alpha).norm(), 1e-5) << "knot " << k;
  }
  // It follows the samples closely (h^2 |a| / 6 is micrometres here) and ends at rest.
  for (int k = 10; k < 140; k += 13)
    EXPECT_LT((at(path, samples[k].t).p - samples[k].p_WO).norm(), 1e-5) << "sample " << k;
  const DesiredState end = at(path, path.endTime());
  EXPECT_LT((end.p - samples.back().p_WO).norm(), 1e-12);
  EXPECT_LT(end.v.norm() + end.w.norm(), 1e-12);
  const DesiredState start = at(path, path.startTime() + 1e-9);
  EXPECT_LT(start.v.norm() + start.a.norm() + start.w.norm(), 1e-6);
}

TEST(PosePath, RefusesTimesThatDoNotIncreaseAndUnevenSamples) {
  auto waypoints = trayWaypoints();
  waypoints[2].t = waypoints[1].t;
  try {
    PosePath::throughWaypoints(waypoints);
    FAIL() << "accepted a repeated time";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("waypoint 3"), std::string::npos) << e.what();
  }
  std::vector<PoseSample> uneven{{0.0, {}, {}}, {0.1, {}, {}}, {0.25, {}, {}}};
  EXPECT_THROW(PosePath::throughSamples(uneven), std::invalid_argument);
  EXPECT_THROW(PosePath::throughWaypoints({}), std::invalid_argument);
}

TEST(PosePath, ATrajectoryCarriesItsPathAndCopiesItWithoutAllocating) {
  TrajectoryConfig c;
  c.type = TrajectoryType::kWaypoints;
  c.path = std::make_shared<const PosePath>(PosePath::throughWaypoints(trayWaypoints()));
  const TrajectoryConfig copy = c;  // shares the path
  EXPECT_EQ(copy.path.get(), c.path.get());
  const DesiredState d = sample(copy, 3.0);
  EXPECT_GT(d.q_WO.angularDistance(Eigen::Quaterniond::Identity()), 5 * kDeg);
  TrajectoryType parsed;
  ASSERT_TRUE(parseTrajectoryType("waypoints", parsed));
  EXPECT_EQ(parsed, TrajectoryType::kWaypoints);
  ASSERT_TRUE(parseTrajectoryType("file", parsed));
  EXPECT_EQ(parsed, TrajectoryType::kFile);
}

TEST(PosePath, ExpAndLogAreInverse) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    Eigen::Vector3d phi(u(rng), u(rng), u(rng));
    phi *= 3.1 * std::abs(u(rng)) / phi.norm();
    EXPECT_LT((logRotation(expRotation(phi)) - phi).norm(), 1e-9);
  }
  EXPECT_LT(logRotation(expRotation(Eigen::Vector3d(1e-14, 0, 0))).norm(), 1e-13);
}

}  // namespace
