#include "coopmanip/grasp/grasp_layout.hpp"

#include <gtest/gtest.h>

#include <random>
#include <set>

#include "coopmanip/grasp/grasp_matrix.hpp"
#include "grasp/grasp_reference.hpp"

namespace coopmanip::grasp {
namespace {

TEST(DefaultMembers, SmallLayoutsUseAllPairsInOrder) {
  std::mt19937_64 rng(1);
  const Eigen::Matrix3Xd p = test::uniform(rng, 3, 4);
  Eigen::Matrix2Xi expected4(2, 6), expected3(2, 3), expected2(2, 1);
  expected4 << 0, 0, 0, 1, 1, 2,  //
      1, 2, 3, 2, 3, 3;
  expected3 << 0, 0, 1,  //
      1, 2, 2;
  expected2 << 0, 1;
  EXPECT_EQ(defaultMembers<kDynamic>(p), expected4);
  EXPECT_EQ(defaultMembers<kDynamic>(p.leftCols(3)), expected3);
  EXPECT_EQ(defaultMembers<kDynamic>(p.leftCols(2)), expected2);
}

// N >= 5: 3N - 6 distinct members, the tetrahedron on grasps 1-4 first, then three members from each further grasp
// to earlier ones; the linkage they make is rigid (the GraspMatrix accepts it).
TEST(DefaultMembers, LargerLayoutsAreBracedByThreeEarlierGrasps) {
  std::mt19937_64 rng(2);
  for (int n = 5; n <= 40; ++n) {
    const Eigen::Matrix3Xd p = test::uniform(rng, 3, n);
    const auto members = defaultMembers<kDynamic>(p);
    ASSERT_EQ(members.cols(), 3 * n - 6);
    std::set<std::pair<int, int>> distinct;
    for (Eigen::Index k = 0; k < members.cols(); ++k) {
      ASSERT_LT(members(0, k), members(1, k));
      distinct.emplace(members(0, k), members(1, k));
      if (k >= 6) {
        ASSERT_EQ(members(1, k), 4 + (k - 6) / 3);
      }
    }
    ASSERT_EQ(distinct.size(), static_cast<std::size_t>(3 * n - 6));
    GraspLayout<kDynamic> layout;
    layout.p_W = p;
    EXPECT_NO_THROW(GraspMatrix<kDynamic>{layout}) << "n = " << n;
  }
}

// The braces prefer near grasps: a grasp next to a cluster is tied to the cluster, not to the far ones.
TEST(DefaultMembers, NearestFirst) {
  Eigen::Matrix3Xd p(3, 8);
  p << 0, 1, 0, 0, 10, 10, 10, 10.2,  //
      0, 0, 1, 0, 0, 1, 0, 0.3,       //
      0, 0, 0, 1, 0, 0, 1, 0.4;
  const auto members = defaultMembers<kDynamic>(p);
  // Grasp 8 (index 7) sits among grasps 5-7 (indices 4-6).
  const auto last = members.rightCols(3);
  for (int k = 0; k < 3; ++k) EXPECT_GE(last(0, k), 4) << last;
}

TEST(CanonicalZAxis, PerpendicularUnit) {
  std::mt19937_64 rng(4);
  for (int c = 0; c < 100; ++c) {
    const Eigen::Vector3d e = test::uniform(rng, 3, 1).normalized();
    const Eigen::Vector3d z = canonicalZAxis(e);
    EXPECT_NEAR(z.dot(e), 0.0, 1e-14);
    EXPECT_NEAR(z.norm(), 1.0, 1e-14);
  }
}

TEST(Centroid, Mean) {
  Eigen::Matrix<double, 3, 2> p;
  p << 0, 2, 0, 4, 0, 6;
  EXPECT_EQ(centroid<2>(p), Eigen::Vector3d(1, 2, 3));
}

}  // namespace
}  // namespace coopmanip::grasp
