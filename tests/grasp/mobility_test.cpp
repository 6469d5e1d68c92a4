#include "coopmanip/grasp/mobility.hpp"

#include <gtest/gtest.h>

#include "coopmanip/grasp/grasp_error.hpp"

namespace coopmanip::grasp {
namespace {

// The reference homework's Problem 1 (d): three 7-DOF arms, 21 = 6 + 12 + 3.
TEST(Mobility, ThreeSevenDofArms) {
  const Mobility m = mobility({7, 7, 7});
  EXPECT_EQ(m.total, 21);
  EXPECT_EQ(m.object, 6);
  EXPECT_EQ(m.internal, 12);
  EXPECT_EQ(m.redundant, 3);
  EXPECT_EQ(m.per_arm, (std::vector<int>{1, 1, 1}));
}

TEST(Mobility, AddsUpForMixedArms) {
  for (const std::vector<int>& arms : {std::vector<int>{6, 6}, {6, 7, 8, 9}, {12, 6}}) {
    const Mobility m = mobility(arms);
    EXPECT_EQ(m.total, m.object + m.internal + m.redundant);
    EXPECT_EQ(m.internal, 6 * static_cast<int>(arms.size()) - 6);
  }
}

TEST(Mobility, RejectsTooFewArmsOrJoints) {
  EXPECT_THROW(mobility({7}), GraspError);
  try {
    mobility({7, 5});
    FAIL();
  } catch (const GraspError& e) {
    EXPECT_EQ(e.grasps(), std::vector<int>{2});
  }
}

}  // namespace
}  // namespace coopmanip::grasp
