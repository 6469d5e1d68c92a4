// The feasibility check of a scenario follows its trajectory as far as the trajectory does something new: a
// long run of a periodic path is checked over one period, with the same figures as a run of that period.

#include "io/feasibility_report.hpp"

#include <gtest/gtest.h>

#include "support/reference_scene.hpp"

namespace {

using namespace coopmanip;
using control::TrajectoryType;

TEST(CheckedSpan, IsWhatTheTrajectoryDoesBeforeItRepeatsOrHolds) {
  control::TrajectoryConfig t;
  t.period = 3.0;
  for (TrajectoryType periodic : {TrajectoryType::kSine, TrajectoryType::kCircleXY, TrajectoryType::kCircleYZ,
                                  TrajectoryType::kPointToPoint}) {
    t.type = periodic;
    EXPECT_EQ(io::checkedSpan(t, 3600.0), 3.0);
    EXPECT_EQ(io::checkedSpan(t, 2.0), 2.0) << "a run shorter than the period: the run";
  }
  t.type = TrajectoryType::kHold;
  EXPECT_EQ(io::checkedSpan(t, 10.0), 0.0);
  t.type = TrajectoryType::kWaypoints;
  t.path = std::make_shared<const control::PosePath>(control::PosePath::throughWaypoints(
      {{0.0, Eigen::Vector3d(0, 0, 0.4), Eigen::Quaterniond::Identity()},
       {4.0, Eigen::Vector3d(0, 0.1, 0.4), Eigen::Quaterniond::Identity()}}));
  EXPECT_EQ(io::checkedSpan(t, 100.0), t.path->endTime());
  EXPECT_EQ(io::checkedSpan(t, 1.0), 1.0);
}

TEST(CheckScenario, AnHoursRunIsCheckedOverItsPeriodWithThePeriodsFigures) {
  const io::Scenario hour = test::referenceScenario({"sim.duration=3600"});
  const io::Scenario period = test::referenceScenario({"sim.duration=3"});
  const sim::LoopModel model(hour.loop);
  const sim::FeasibilityReport a = io::checkScenario(hour, model), b = io::checkScenario(period, model);
  EXPECT_EQ(a.samples, 301);
  EXPECT_EQ(a.samples, b.samples);
  ASSERT_EQ(a.arms.size(), 2u);
  for (std::size_t i = 0; i < a.arms.size(); ++i) {
    EXPECT_EQ(a.arms[i].manipulability, b.arms[i].manipulability);
    EXPECT_EQ(a.arms[i].torque_ratio, b.arms[i].torque_ratio);
  }
  EXPECT_TRUE(a.feasible());
}

}  // namespace
