// The load distributions the schemes choose between: the minimum-norm G^+ makes the wrench asked and is the
// least of all grasp wrenches that do, but twists the object (internal moments, no tension) where the
// virtual linkage's G^-1 [W; 0; 0] does not; and the scheme names read back.

#include <gtest/gtest.h>

#include <random>

#include "coopmanip/control/controller_stages.hpp"
#include "coopmanip/control/scheme.hpp"
#include "coopmanip/grasp/grasp_matrix.hpp"

namespace {

using namespace coopmanip;
using Grasp = grasp::GraspMatrix<control::kAnyArms>;
using Stacked = grasp::GraspTypes<control::kAnyArms>::Stacked;
using Vector6 = model::Vector6;

// Three grasps at different heights around a reference point off their centroid (a table top held at its
// edges, its COM below them).
Grasp threeGrasps() {
  grasp::GraspLayout<control::kAnyArms> layout = grasp::placeholderLayout<control::kAnyArms>(3);
  layout.p_W.resize(3, 3);
  layout.p_W << 0.4, -0.2, -0.2,  //
      0.0, 0.35, -0.35,           //
      0.05, 0.0, 0.1;
  layout.p_WO = Eigen::Vector3d(0.05, 0.02, -0.1);
  layout.z_W.reset();
  return Grasp(layout);
}

double norm(const Stacked& f, const Stacked& m) { return std::sqrt(f.squaredNorm() + m.squaredNorm()); }

TEST(MinimumNormWrenches, MakeTheWrenchAskedWithTheLeastGraspWrenches) {
  const Grasp grasp = threeGrasps();
  Vector6 W;
  W << 1.0, -2.0, 30.0, 0.5, -1.5, 0.8;
  Stacked f, m;
  control::minimumNormWrenches(grasp, W, f, m);
  EXPECT_LT((grasp.resultant(f, m) - W).norm(), 1e-12);
  // Any other grasp wrenches making W differ from these by internal forces: adding some makes them larger.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    grasp::GraspTypes<control::kAnyArms>::Tensions t(grasp.memberCount());
    grasp::GraspTypes<control::kAnyArms>::InternalMoments tau(grasp.internalMomentCount());
    for (int j = 0; j < t.size(); ++j) t[j] = normal(rng);
    for (int j = 0; j < tau.size(); ++j) tau[j] = normal(rng);
    Stacked f_int, m_int;
    grasp.solve(Vector6::Zero(), t, tau, f_int, m_int);
    EXPECT_GT(norm(f + f_int, m + m_int), norm(f, m));
  }
}

TEST(MinimumNormWrenches, TwistWhereTheVirtualLinkageDoesNot) {
  const Grasp grasp = threeGrasps();
  Vector6 W;
  W << 0.0, 0.0, 49.0, 0.0, 2.0, 0.0;  // carrying a 5 kg top, tilting it
  Stacked f, m, f_vl, m_vl;
  control::minimumNormWrenches(grasp, W, f, m);
  grasp.solve(W, grasp::GraspTypes<control::kAnyArms>::Tensions::Zero(grasp.memberCount()),
              grasp::GraspTypes<control::kAnyArms>::InternalMoments::Zero(grasp.internalMomentCount()), f_vl, m_vl);
  EXPECT_LT(grasp.tensions(f_vl).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(grasp.internalMoments(m_vl).cwiseAbs().maxCoeff(), 1e-12);
  // G^+ f_i = y_f - r_i x y_m: the members' force differences are across them, so no tension; but every grasp
  // gets the same moment y_m, which twists and bends the object between the grasps.
  EXPECT_LT(grasp.tensions(f).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(grasp.internalMoments(m).cwiseAbs().maxCoeff(), 0.1) << "G+ twists or bends the object";
}

TEST(SchemeNames, ReadBackAndRefuseOthers) {
  for (control::Scheme s : control::kSchemes) {
    control::Scheme back = control::Scheme::kAugmentedObject;
    ASSERT_TRUE(control::parseScheme(control::schemeName(s), back));
    EXPECT_EQ(back, s);
  }
  for (control::LoadDistribution d : control::kLoadDistributions) {
    control::LoadDistribution back = control::LoadDistribution::kVirtualLinkage;
    ASSERT_TRUE(control::parseLoadDistribution(control::loadDistributionName(d), back));
    EXPECT_EQ(back, d);
  }
  control::Scheme s;
  EXPECT_FALSE(control::parseScheme("centralised", s));
  EXPECT_TRUE(control::distributesWrench(control::Scheme::kObjectImpedance));
  EXPECT_FALSE(control::distributesWrench(control::Scheme::kLeaderFollower));
}

}  // namespace
