// Every trajectory's velocity and acceleration against finite differences of its position.

#include "coopmanip/control/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace coopmanip::control;

class EveryTrajectory : public ::testing::TestWithParam<TrajectoryType> {};

TEST_P(EveryTrajectory, DerivativesMatchFiniteDifferences) {
  TrajectoryConfig c;
  c.type = GetParam();
  c.amplitude = 0.12;
  c.period = 2.5;
  const double h = 1e-5;
  for (double t = 0.05; t < 6.0; t += 0.173) {
    const DesiredState d = sample(c, t), dp = sample(c, t + h), dm = sample(c, t - h);
    EXPECT_LT((d.v - (dp.p - dm.p) / (2 * h)).norm(), 1e-7) << "t = " << t;
    EXPECT_LT((d.a - (dp.v - dm.v) / (2 * h)).norm(), 1e-6) << "t = " << t;
    EXPECT_TRUE(d.q_WO.isApprox(c.orientation));
  }
}

TEST_P(EveryTrajectory, StartsAtTheCenterAndNamesRoundTrip) {
  TrajectoryConfig c;
  c.type = GetParam();
  EXPECT_LT((sample(c, 0.0).p - c.center).norm(), 1e-12);
  EXPECT_LT((sample(c, -1.0).p - c.center).norm(), 1e-12);  // before the start: the start
  TrajectoryType parsed;
  ASSERT_TRUE(parseTrajectoryType(trajectoryName(c.type), parsed));
  EXPECT_EQ(parsed, c.type);
}

INSTANTIATE_TEST_SUITE_P(Trajectory, EveryTrajectory,
                         ::testing::Values(TrajectoryType::kSine, TrajectoryType::kHold,
                                           TrajectoryType::kCircleXY, TrajectoryType::kCircleYZ,
                                           TrajectoryType::kPointToPoint));

TEST(Trajectory, SineIsTheHomeworks) {
  const TrajectoryConfig c;  // defaults: y = 0.15 sin(2 pi t / 3) at z = 0.4
  for (double t : {0.3, 0.75, 1.9}) {
    const DesiredState d = sample(c, t);
    EXPECT_NEAR(d.p.y(), 0.15 * std::sin(2 * M_PI * t / 3), 1e-12);
    EXPECT_NEAR(d.p.x(), 0.0, 1e-12);
    EXPECT_NEAR(d.p.z(), 0.4, 1e-12);
  }
}

TEST(Trajectory, CirclesKeepTheirRadiusInTheirPlane) {
  TrajectoryConfig c;
  c.type = TrajectoryType::kCircleXY;
  for (double t = 0; t < 3; t += 0.1) {
    const DesiredState d = sample(c, t);
    EXPECT_NEAR((d.p - (c.center - Eigen::Vector3d(c.amplitude, 0, 0))).norm(), c.amplitude, 1e-12);
    EXPECT_NEAR(d.p.z(), c.center.z(), 1e-12);
  }
  c.type = TrajectoryType::kCircleYZ;
  for (double t = 0; t < 3; t += 0.1) {
    const DesiredState d = sample(c, t);
    EXPECT_NEAR((d.p - (c.center + Eigen::Vector3d(0, 0, c.amplitude))).norm(), c.amplitude, 1e-12);
    EXPECT_NEAR(d.p.x(), c.center.x(), 1e-12);
  }
}

TEST(Trajectory, PointToPointArrivesAtRestAndStays) {
  TrajectoryConfig c;
  c.type = TrajectoryType::kPointToPoint;
  c.period = 2.0;
  for (double t : {2.0, 2.5, 10.0}) {
    const DesiredState d = sample(c, t);
    EXPECT_LT((d.p - c.target).norm(), 1e-12);
    EXPECT_LT(d.v.norm(), 1e-12);
    EXPECT_LT(d.a.norm(), 1e-12);
  }
  EXPECT_LT(sample(c, 0.0).v.norm(), 1e-12);  // and leaves at rest
}

TEST(Trajectory, UnknownNamesAreRejected) {
  TrajectoryType t = TrajectoryType::kHold;
  EXPECT_FALSE(parseTrajectoryType("zigzag", t));
  EXPECT_EQ(t, TrajectoryType::kHold);
}

}  // namespace

// Trajectory changes while running: continuous position, velocity and acceleration through the change and
// at the end of the blend, derivatives consistent with each other, and chained changes.
namespace blend_tests {

DesiredState evalAt(TrajectoryBlend& blend, const TrajectoryConfig& current, double clock, double t) {
  TrajectoryBlend copy = blend;  // apply() drops finished stages: evaluate on a copy so any t can be asked
  return copy.apply(sample(current, t - clock), t);
}

TEST(TrajectoryBlend, ChangesAreSmoothAndConsistent) {
  TrajectoryConfig a;  // the homework's sine
  TrajectoryConfig b = a;
  b.amplitude = 0.05;
  b.period = 1.5;
  TrajectoryConfig c = a;
  c.type = TrajectoryType::kCircleYZ;
  c.amplitude = 0.08;

  TrajectoryBlend blend;
  blend.duration = 1.0;
  // a until 2.3 s, then b (same type: same clock), then c at 2.8 s (new clock) while b still blends in.
  blend.leave(a, 0.0, 2.3);
  blend.leave(b, 0.0, 2.8);
  const TrajectoryConfig& current = c;
  const double clock = 2.8;

  const auto at = [&](double t) {
    if (t < 2.3) return sample(a, t);
    if (t < 2.8) {
      TrajectoryBlend first;
      first.duration = 1.0;
      first.leave(a, 0.0, 2.3);
      return evalAt(first, b, 0.0, t);
    }
    return evalAt(blend, current, clock, t);
  };
  const double h = 1e-6;
  for (double t : {2.3, 2.8, 3.3, 3.8}) {  // the changes and the blends' ends: no jumps
    const DesiredState before = at(t - 1e-9), after = at(t + 1e-9);
    EXPECT_LT((before.p - after.p).norm(), 1e-7) << t;
    EXPECT_LT((before.v - after.v).norm(), 1e-6) << t;
    EXPECT_LT((before.a - after.a).norm(), 1e-4) << t;
  }
  for (double t = 2.35; t < 3.8; t += 0.05) {  // inside the blends: v and a are the derivatives
    const DesiredState lo = at(t - h), mid = at(t), hi = at(t + h);
    EXPECT_LT(((hi.p - lo.p) / (2 * h) - mid.v).norm(), 1e-5) << t;
    EXPECT_LT(((hi.v - lo.v) / (2 * h) - mid.a).norm(), 1e-3) << t;
  }
  const DesiredState end = at(4.0), target = sample(c, 4.0 - clock);
  EXPECT_LT((end.p - target.p).norm(), 1e-12);
  TrajectoryBlend finished = blend;
  finished.apply(sample(c, 1.2), 4.0);
  EXPECT_EQ(finished.count, 0) << "finished stages are dropped";
}

TEST(TrajectoryBlend, NoChangeIsTheTrajectoryItself) {
  TrajectoryBlend blend;
  const TrajectoryConfig a;
  const DesiredState d = blend.apply(sample(a, 0.7), 0.7);
  EXPECT_EQ(d.p, sample(a, 0.7).p);
  EXPECT_EQ(blend.count, 0);
}

}  // namespace blend_tests
