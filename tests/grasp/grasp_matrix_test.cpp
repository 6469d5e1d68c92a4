#include "coopmanip/grasp/grasp_matrix.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "coopmanip/grasp/grasp_error.hpp"
#include "grasp/grasp_reference.hpp"
#include "support/alloc_counter.hpp"

namespace coopmanip::grasp {
namespace {

using test::referenceGrasp;
using test::relativeError;
using test::uniform;
using Layout = GraspLayout<kDynamic>;
using Grasp = GraspMatrix<kDynamic>;

std::vector<std::pair<int, int>> pairsOf(const Eigen::Matrix2Xi& members) {
  std::vector<std::pair<int, int>> out;
  for (Eigen::Index k = 0; k < members.cols(); ++k) out.emplace_back(members(0, k), members(1, k));
  return out;
}

// A random layout of n grasps: points in a box of random size and offset, O near them, random z axes.
Layout randomLayout(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> log_scale(-1.0, 1.0);
  const double scale = std::pow(10.0, log_scale(rng));
  Layout layout;
  const Eigen::Vector3d offset = 3.0 * uniform(rng, 3, 1);
  layout.p_W = (scale * uniform(rng, 3, n)).colwise() + offset;
  layout.p_WO = offset + scale * uniform(rng, 3, 1);
  layout.z_W = uniform(rng, 3, n);
  return layout;
}

// Seeded random layouts, N = 2 ... 12: the closed-form solve reproduces the requested resultant, tensions and
// internal moments through the reference G, agrees with a dense solve of G, and decompose() inverts it.
TEST(GraspMatrix, RandomLayoutsSolveAgainstDenseG) {
  std::mt19937_64 rng(20261212);
  int cases = 0, skipped = 0;
  double worst_request = 0.0, worst_dense = 0.0, worst_roundtrip = 0.0;
  for (int n = 2; n <= 12; ++n) {
    for (int c = 0; c < 40; ++c) {
      const Layout layout = randomLayout(rng, n);
      const Grasp grasp(layout);
      const auto ref = referenceGrasp(layout.p_W, *layout.p_WO, pairsOf(grasp.members()), *layout.z_W);
      // Random layouts include a few nearly degenerate ones; the 1e-9 promise is for well-conditioned G.
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(ref.G);
      const double cond = svd.singularValues()(0) / svd.singularValues().tail(1)(0);
      if (cond > 1e5) {
        ++skipped;
        continue;
      }
      ++cases;

      const Eigen::Matrix<double, 6, 1> F = 10.0 * uniform(rng, 6, 1);
      const Eigen::VectorXd t = 5.0 * uniform(rng, grasp.memberCount(), 1);
      const Eigen::VectorXd tau = uniform(rng, grasp.internalMomentCount(), 1);
      Eigen::VectorXd f, m;
      grasp.solve(F, t, tau, f, m);
      ASSERT_TRUE(f.allFinite() && m.allFinite());

      Eigen::VectorXd fm(6 * n), request(6 * n);
      fm << f, m;
      request << F, t, tau;
      worst_request = std::max(worst_request, relativeError(ref.G * fm, request));
      worst_dense = std::max(worst_dense, relativeError(fm, ref.G.fullPivLu().solve(request)));

      Eigen::Matrix<double, 6, 1> F_back;
      Eigen::VectorXd t_back, tau_back;
      grasp.decompose(f, m, F_back, t_back, tau_back);
      Eigen::VectorXd back(6 * n);
      back << F_back, t_back, tau_back;
      worst_roundtrip = std::max(worst_roundtrip, relativeError(back, request));

      // Library blocks against the definitions.
      ASSERT_LT(relativeError(grasp.G(), ref.G), 1e-9) << "n = " << n;
      ASSERT_LT(relativeError(grasp.E(), ref.E), 1e-12) << "n = " << n;
    }
  }
  std::printf("%d cases (%d ill-conditioned skipped): worst relative error %.1e request, %.1e dense, %.1e round trip\n",
              cases, skipped, worst_request, worst_dense, worst_roundtrip);
  EXPECT_LT(worst_request, 1e-9);
  EXPECT_LT(worst_dense, 1e-9);
  EXPECT_LT(worst_roundtrip, 1e-9);
  EXPECT_GE(cases, 400) << skipped << " layouts were too ill-conditioned";
}

// decompose() of arbitrary wrenches (not produced by solve) equals G [f; m] of the reference.
TEST(GraspMatrix, RandomWrenchesDecomposeLikeG) {
  std::mt19937_64 rng(7);
  for (int n = 2; n <= 12; ++n) {
    for (int c = 0; c < 20; ++c) {
      const Layout layout = randomLayout(rng, n);
      const Grasp grasp(layout);
      const auto ref = referenceGrasp(layout.p_W, *layout.p_WO, pairsOf(grasp.members()), *layout.z_W);
      const Eigen::VectorXd f = 10.0 * uniform(rng, 3 * n, 1), m = uniform(rng, 3 * n, 1);
      Eigen::Matrix<double, 6, 1> F;
      Eigen::VectorXd t, tau;
      grasp.decompose(f, m, F, t, tau);
      Eigen::VectorXd got(6 * n), fm(6 * n);
      got << F, t, tau;
      fm << f, m;
      const Eigen::VectorXd want = ref.G * fm;
      ASSERT_LT(relativeError(got, want), 1e-8) << "n = " << n << " case " << c;
    }
  }
}

// theory.md's analytic case: an equilateral triangle, each grasp pushing 1 N toward the centroid, puts -1/sqrt(3) N
// (compression) in every member.
TEST(GraspMatrix, EquilateralTriangleAnalytic) {
  GraspLayout<3> layout;
  for (int i = 0; i < 3; ++i) {
    const double a = 2.0 * M_PI * i / 3.0;
    layout.p_W.col(i) << std::cos(a), std::sin(a), 0.0;
  }
  layout.p_WO = Eigen::Vector3d::Zero();
  const GraspMatrix<3> grasp(layout);
  Eigen::Matrix<double, 9, 1> f;
  for (int i = 0; i < 3; ++i) f.segment<3>(3 * i) = -layout.p_W.col(i).normalized();
  const auto t = grasp.tensions(f);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(t(k), -1.0 / std::sqrt(3.0), 1e-14);
  // And the solve of those tensions with no resultant gives back the inward pushes.
  Eigen::Matrix<double, 9, 1> f_back, m_back;
  grasp.solve(Eigen::Matrix<double, 6, 1>::Zero(), t, Eigen::Matrix<double, 9, 1>::Zero(), f_back, m_back);
  EXPECT_LT((f_back - f).norm(), 1e-14);
  EXPECT_EQ(m_back.norm(), 0.0);
}

// Ebar for N >= 3 is the pseudo-inverse, not the pairwise (f_j - f_i).e_ij / 2: on a right triangle they differ.
TEST(GraspMatrix, EbarIsNotThePairwiseFormula) {
  GraspLayout<3> layout;
  layout.p_W << 0, 1, 0, 0, 0, 1, 0, 0, 0;
  const GraspMatrix<3> grasp(layout);
  Eigen::Matrix<double, 9, 1> f = Eigen::Matrix<double, 9, 1>::Zero();
  f.segment<3>(3) << 1, 0, 0;   // pull grasp 2 away from grasp 1 along x ...
  f.segment<3>(0) << -1, 0, 0;  // ... balanced at grasp 1: a pure tension in member (1,2)
  const auto t = grasp.tensions(f);
  EXPECT_NEAR(t(0), 1.0, 1e-14);
  EXPECT_NEAR(t(1), 0.0, 1e-14);
  EXPECT_NEAR(t(2), 0.0, 1e-14);
  // The pairwise formula would put (f_3 - f_2).e_23 / 2 = -1/(2 sqrt 2) into member (2,3).
  const Eigen::Vector3d e23 = (layout.p_W.col(2) - layout.p_W.col(1)).normalized();
  EXPECT_GT(std::abs(0.5 * e23.dot(f.segment<3>(6) - f.segment<3>(3))), 0.3);
}

// Positive t is tension: grasps pushed toward each other carry a negative tension, for N = 2 and N = 4.
TEST(GraspMatrix, TensionSign) {
  GraspLayout<2> two;
  two.p_W << 0, 0, -0.16, 0.17, 0.4, 0.4;  // rows x, y, z; one column per grasp
  const GraspMatrix<2> g2(two);
  Eigen::Matrix<double, 6, 1> f;
  f << 0, 15, 0, 0, -15, 0;  // grasp 1 pushes +y toward grasp 2, grasp 2 pushes -y toward grasp 1
  EXPECT_NEAR(g2.tensions(f)(0), -15.0, 1e-12);

  GraspLayout<4> four;
  four.p_W << 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
  const GraspMatrix<4> g4(four);
  Eigen::Matrix<double, 6, 1> F = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> t = -Eigen::Matrix<double, 6, 1>::Ones();
  Eigen::Matrix<double, 12, 1> f4, m4;
  g4.solve(F, t, Eigen::Matrix<double, 12, 1>::Zero(), f4, m4);
  const Eigen::Vector3d c = four.p_W.rowwise().mean();
  for (int i = 0; i < 4; ++i) EXPECT_LT(f4.segment<3>(3 * i).dot(four.p_W.col(i) - c), 0.0) << "grasp " << i + 1;
}

// N = 2 with zero internal moments: both grasp moments lie along e and are equal, whatever the z axes.
TEST(GraspMatrix, TwoGraspsZeroInternalMomentsAlongGraspLine) {
  std::mt19937_64 rng(3);
  for (int c = 0; c < 50; ++c) {
    GraspLayout<2> layout;
    layout.p_W = uniform(rng, 3, 2);
    layout.p_WO = uniform(rng, 3, 1);
    layout.z_W = uniform(rng, 3, 2);
    const GraspMatrix<2> grasp(layout);
    const Eigen::Matrix<double, 6, 1> F = 10.0 * uniform(rng, 6, 1);
    Eigen::Matrix<double, 1, 1> t;
    t << -15.0;
    Eigen::Matrix<double, 6, 1> f, m;
    grasp.solve(F, t, Eigen::Matrix<double, 5, 1>::Zero(), f, m);
    const Eigen::Vector3d e = (layout.p_W.col(1) - layout.p_W.col(0)).normalized();
    EXPECT_LT((m.segment<3>(0) - m.segment<3>(3)).norm(), 1e-12);
    EXPECT_LT(m.segment<3>(0).cross(e).norm(), 1e-12);
    EXPECT_NEAR(grasp.tensions(f)(0), -15.0, 1e-12);
  }
}

// The no-z-axis canonical choice is perpendicular to the grasp line and reproducible.
TEST(GraspMatrix, TwoGraspsCanonicalAxes) {
  GraspLayout<2> layout;
  layout.p_W << 0, 0, -0.16, 0.17, 0.4, 0.4;
  const GraspMatrix<2> grasp(layout);
  const Eigen::Vector3d e = grasp.memberDirections().col(0);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(grasp.bendingAxesZ().col(i).dot(e), 0.0, 1e-15);
    EXPECT_NEAR(grasp.bendingAxesZ().col(i).norm(), 1.0, 1e-15);
  }
  EXPECT_NEAR(grasp.bendingAxesZ().col(0).z(), 1.0, 1e-15);  // horizontal grasp line: world z
  EXPECT_NEAR(canonicalZAxis(Eigen::Vector3d::UnitZ()).x(), 1.0, 1e-15);  // vertical: world x
}

// update() moves the grasps keeping the members: the result matches a freshly built linkage.
TEST(GraspMatrix, UpdateMatchesFreshConstruction) {
  std::mt19937_64 rng(11);
  for (int n : {2, 3, 5, 9}) {
    Layout layout = randomLayout(rng, n);
    Grasp grasp(layout);
    Layout moved = layout;
    moved.p_W += 0.01 * uniform(rng, 3, n);
    *moved.p_WO += 0.01 * uniform(rng, 3, 1);
    moved.members = grasp.members();
    grasp.update(moved.p_W, *moved.p_WO, *moved.z_W);
    const Grasp fresh(moved);
    EXPECT_LT(relativeError(grasp.G(), fresh.G()), 1e-14) << "n = " << n;
  }
}

// Fixed sizes (N = 2, 3): update, solve and decompose allocate nothing.
template <int N>
void expectNoAllocation() {
  if (!test::allocationCountingAvailable()) GTEST_SKIP() << "allocations are not counted in sanitizer builds";
  std::mt19937_64 rng(5);
  GraspLayout<N> layout;
  layout.p_W = uniform(rng, 3, N);
  layout.z_W = uniform(rng, 3, N);
  GraspMatrix<N> grasp(layout);
  typename GraspMatrix<N>::Points p = layout.p_W;
  typename GraspMatrix<N>::Wrench F = GraspMatrix<N>::Wrench::Ones();
  typename GraspMatrix<N>::Tensions t = GraspMatrix<N>::Tensions::Ones();
  typename GraspMatrix<N>::InternalMoments tau = GraspMatrix<N>::InternalMoments::Zero();
  typename GraspMatrix<N>::Stacked f, m;
  typename GraspMatrix<N>::Wrench F_back;
  std::size_t allocations;
  {
    test::AllocationCounter counter;
    for (int k = 0; k < 100; ++k) {
      p(0, 0) += 1e-4;
      grasp.update(p, Eigen::Vector3d::Zero(), *layout.z_W);
      grasp.solve(F, t, tau, f, m);
      grasp.decompose(f, m, F_back, t, tau);
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(F_back.isApprox(F, 1e-9));
}

TEST(GraspMatrix, FixedSizeTwoAllocatesNothing) { expectNoAllocation<2>(); }
TEST(GraspMatrix, FixedSizeThreeAllocatesNothing) { expectNoAllocation<3>(); }

// Bounded sizes (N known at run time, at most kMaxGrasps): the same, for every N from 2 to 8, and the same
// numbers as the dynamic linkage to the last bit.
TEST(GraspMatrix, BoundedSizesAllocateNothingAndAgreeWithDynamic) {
  using Bounded = GraspMatrix<kBounded>;
  std::mt19937_64 rng(17);
  for (int n = 2; n <= kMaxGrasps; ++n) {
    const Layout dynamic = randomLayout(rng, n);
    GraspLayout<kBounded> layout;
    layout.p_W = dynamic.p_W;
    layout.p_WO = dynamic.p_WO;
    layout.z_W = *dynamic.z_W;
    Bounded grasp(layout);
    const Grasp reference(dynamic);
    EXPECT_EQ(relativeError(grasp.G(), reference.G()), 0.0) << "n = " << n;
    Bounded::Points p = layout.p_W;
    const Bounded::Wrench F = Bounded::Wrench::Ones();
    Bounded::Tensions t;
    t.setConstant(grasp.memberCount(), -5.0);
    Bounded::InternalMoments tau;
    tau.setConstant(grasp.internalMomentCount(), 0.1);
    Bounded::Stacked f, m;
    Bounded::Wrench F_back;
    Bounded::Tensions t_back;
    Bounded::InternalMoments tau_back;
    // The cycles run in every build; sanitizer builds cannot count their allocations.
    std::size_t allocations = 0;
    {
      test::AllocationCounter counter;
      for (int k = 0; k < 20; ++k) {
        p(0, 0) += 1e-5;
        grasp.update(p, *layout.p_WO, *layout.z_W);
        grasp.solve(F, t, tau, f, m);
        grasp.decompose(f, m, F_back, t_back, tau_back);
      }
      allocations = counter.count();
    }
    if (test::allocationCountingAvailable()) EXPECT_EQ(allocations, 0u) << "n = " << n;
    EXPECT_TRUE(F_back.isApprox(F, 1e-8)) << "n = " << n;
    EXPECT_TRUE(t_back.isApprox(t, 1e-8)) << "n = " << n;
    EXPECT_TRUE(tau_back.isApprox(tau, 1e-8)) << "n = " << n;
  }
}

// The counter itself sees both operator new and Eigen's aligned malloc, so the tests above can fail.
TEST(AllocationCounter, SeesNewAndEigen) {
  if (!test::allocationCountingAvailable()) GTEST_SKIP() << "allocations are not counted in sanitizer builds";
  test::AllocationCounter counter;
  auto* v = new std::vector<int>(10);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(100);
  EXPECT_GE(counter.count(), 3u);
  delete v;
  EXPECT_EQ(x.size(), 100);
}

// Fixed and dynamic sizes agree.
TEST(GraspMatrix, FixedAndDynamicAgree) {
  std::mt19937_64 rng(9);
  GraspLayout<3> fixed;
  fixed.p_W = uniform(rng, 3, 3);
  Layout dynamic;
  dynamic.p_W = fixed.p_W;
  dynamic.p_WO = fixed.p_WO;
  const GraspMatrix<3> a(fixed);
  const Grasp b(dynamic);
  EXPECT_EQ(relativeError(a.G(), b.G()), 0.0);
}

// An explicit, rigid member list that is not Henneberg-ordered (an octahedron has no tetrahedron in it) goes
// through the general E^T E path and still matches the reference.
TEST(GraspMatrix, OctahedronMembersGeneralPath) {
  std::mt19937_64 rng(13);
  Layout layout;
  layout.p_W.resize(3, 6);
  layout.p_W << 1, -1, 0, 0, 0, 0,  //
      0, 0, 1, -1, 0, 0,            //
      0, 0, 0, 0, 1, -1;
  layout.p_W += 0.1 * uniform(rng, 3, 6);
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < 6; ++i)
    for (int j = i + 1; j < 6; ++j)
      if (j != i + 1 || i % 2 == 1) pairs.emplace_back(i, j);  // all but the opposite pairs (0,1), (2,3), (4,5)
  ASSERT_EQ(pairs.size(), 12u);
  Eigen::Matrix2Xi members(2, 12);
  for (int k = 0; k < 12; ++k) members.col(k) << pairs[k].first, pairs[k].second;
  layout.members = members;
  const Grasp grasp(layout);
  const auto ref = referenceGrasp(layout.p_W, layout.p_W.rowwise().mean(), pairs);  // default O: the centroid
  EXPECT_LT(relativeError(grasp.G(), ref.G), 1e-9);
  const Eigen::VectorXd f = uniform(rng, 18, 1);
  EXPECT_LT(relativeError(grasp.tensions(f), ref.Ebar * f), 1e-9);
}

// ---- Degenerate layouts raise and name the grasps at fault -------------------------------------------------------

template <typename F>
std::vector<int> faultOf(F&& build) {
  try {
    build();
  } catch (const GraspError& e) {
    EXPECT_STRNE(e.what(), "");
    return e.grasps();
  }
  ADD_FAILURE() << "no GraspError";
  return {};
}

Layout layoutOf(std::initializer_list<Eigen::Vector3d> points) {
  Layout layout;
  layout.p_W.resize(3, static_cast<Eigen::Index>(points.size()));
  int i = 0;
  for (const auto& p : points) layout.p_W.col(i++) = p;
  return layout;
}

TEST(GraspMatrixDegenerate, CoincidentPoints) {
  using V = Eigen::Vector3d;
  EXPECT_EQ(faultOf([] { Grasp(layoutOf({V(0, 0, 0), V(0, 0, 0)})); }), (std::vector<int>{1, 2}));
  EXPECT_EQ(faultOf([] { Grasp(layoutOf({V(0, 0, 0), V(1, 0, 0), V(1, 0, 0)})); }), (std::vector<int>{2, 3}));
  // N = 6: grasps 2 and 6 coincide (not a default member): the layout is still rejected.
  EXPECT_EQ(faultOf([] {
              Grasp(layoutOf({V(0, 0, 0), V(1, 0, 0), V(0, 1, 0), V(0, 0, 1), V(1, 1, 1), V(1, 0, 0)}));
            }),
            (std::vector<int>{2, 6}));
}

TEST(GraspMatrixDegenerate, CollinearThree) {
  using V = Eigen::Vector3d;
  EXPECT_EQ(faultOf([] { Grasp(layoutOf({V(0, 0, 0), V(1, 1, 1), V(2, 2, 2)})); }), (std::vector<int>{1, 2, 3}));
}

TEST(GraspMatrixDegenerate, CoplanarFour) {
  using V = Eigen::Vector3d;
  EXPECT_EQ(faultOf([] { Grasp(layoutOf({V(0, 0, 0), V(1, 0, 0), V(0, 1, 0), V(1, 1, 0)})); }),
            (std::vector<int>{1, 2, 3, 4}));
  // Three of the four collinear is named as such.
  EXPECT_EQ(faultOf([] { Grasp(layoutOf({V(0, 0, 0), V(1, 0, 0), V(0, 1, 0), V(2, 0, 0)})); }),
            (std::vector<int>{1, 2, 4}));
  // A flat table held at five points cannot be braced by a 3D truss either.
  EXPECT_EQ(faultOf([] {
              Grasp(layoutOf({V(0, 0, 0), V(1, 0, 0), V(0, 1, 0), V(1, 1, 0), V(2, 3, 0)}));
            }),
            (std::vector<int>{1, 2, 3, 4}));
}

TEST(GraspMatrixDegenerate, BadBracesOfALaterGrasp) {
  using V = Eigen::Vector3d;
  Layout layout = layoutOf({V(0, 0, 0), V(1, 0, 0), V(0, 1, 0), V(0, 0, 1), V(1, 1, 0)});
  Eigen::Matrix2Xi members(2, 9);
  members << 0, 0, 0, 1, 1, 2, 0, 1, 2,  //
      1, 2, 3, 2, 3, 3, 4, 4, 4;
  layout.members = members;  // grasp 5 braced by 1, 2, 3: all four in z = 0
  EXPECT_EQ(faultOf([&] { Grasp{layout}; }), (std::vector<int>{1, 2, 3, 5}));
}

TEST(GraspMatrixDegenerate, MemberLists) {
  using V = Eigen::Vector3d;
  const Layout base = layoutOf({V(0, 0, 0), V(1, 0, 0), V(0, 1, 0), V(0, 0, 1)});
  auto with = [&](Eigen::Matrix2Xi members) {
    Layout l = base;
    l.members = std::move(members);
    return l;
  };
  // Wrong size.
  EXPECT_THROW(Grasp(with(Eigen::Matrix2Xi::Zero(2, 5))), GraspError);
  // Out of range, self, duplicate.
  Eigen::Matrix2Xi m(2, 6);
  m << 0, 0, 0, 1, 1, 2, 1, 2, 3, 2, 3, 4;
  EXPECT_THROW(Grasp(with(m)), GraspError);
  m << 0, 0, 0, 1, 1, 2, 1, 2, 3, 2, 3, 2;
  EXPECT_EQ(faultOf([&] { Grasp(with(m)); }), (std::vector<int>{3}));
  m << 0, 0, 0, 1, 1, 1, 1, 2, 3, 2, 3, 2;
  EXPECT_EQ(faultOf([&] { Grasp(with(m)); }), (std::vector<int>{2, 3}));
  // The right count, but grasp 6 has two members while 1-5 are over-braced: flexible.
  Layout six = layoutOf({V(0, 0, 0), V(1, 0, 0), V(0, 1, 0), V(0, 0, 1), V(1, 1, 1), V(2, 0, 1)});
  Eigen::Matrix2Xi m6(2, 12);
  m6 << 0, 0, 0, 1, 1, 2, 0, 1, 2, 3, 0, 1,  //
      1, 2, 3, 2, 3, 3, 4, 4, 4, 4, 5, 5;
  six.members = m6;
  EXPECT_EQ(faultOf([&] { Grasp{six}; }), (std::vector<int>{6}));
  // An octahedron flattened into a plane: right count and degrees, but a self-stress.
  Layout flat = layoutOf({V(1, 0, 0), V(-1, 0, 0), V(0, 1, 0), V(0, -1, 0), V(0.3, 0.2, 0), V(-0.2, 0.1, 0)});
  Eigen::Matrix2Xi oct(2, 12);
  oct << 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 3, 3,  //
      2, 3, 4, 5, 2, 3, 4, 5, 4, 5, 4, 5;
  flat.members = oct;
  EXPECT_FALSE(faultOf([&] { Grasp{flat}; }).empty());
}

TEST(GraspMatrixDegenerate, ZAxisAlongGraspLine) {
  GraspLayout<2> layout;
  layout.p_W << 0, 0, -0.16, 0.17, 0.4, 0.4;
  layout.z_W = Eigen::Matrix<double, 3, 2>();
  *layout.z_W << 0, 0, 0, 1, 1, 0;  // columns: z_1 = world z, z_2 = world y (along the grasp line)
  EXPECT_EQ(faultOf([&] { GraspMatrix<2>{layout}; }), (std::vector<int>{2}));
  *layout.z_W << 0, 0, 1, 0, 0, 1;  // z_1 along the grasp line
  EXPECT_EQ(faultOf([&] { GraspMatrix<2>{layout}; }), (std::vector<int>{1}));
  *layout.z_W << 0, 0, 0, 0, 0, 1;  // z_1 zero
  EXPECT_EQ(faultOf([&] { GraspMatrix<2>{layout}; }), (std::vector<int>{1}));
}

TEST(GraspMatrixDegenerate, NonFinite) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  GraspLayout<3> layout;
  layout.p_W << 0, 1, 0, 0, 0, 1, 0, 0, 0;
  GraspMatrix<3> grasp(layout);
  GraspLayout<3> bad = layout;
  bad.p_W(2, 1) = nan;
  EXPECT_EQ(faultOf([&] { GraspMatrix<3>{bad}; }), (std::vector<int>{2}));
  bad = layout;
  bad.p_WO = Eigen::Vector3d(inf, 0, 0);
  EXPECT_THROW(GraspMatrix<3>{bad}, GraspError);
  EXPECT_THROW(grasp.update(bad.p_W, *bad.p_WO), GraspError);

  Eigen::Matrix<double, 6, 1> F = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 3, 1> t = Eigen::Matrix<double, 3, 1>::Zero();
  Eigen::Matrix<double, 9, 1> tau = Eigen::Matrix<double, 9, 1>::Zero(), f, m;
  F(4) = nan;
  EXPECT_THROW(grasp.solve(F, t, tau, f, m), GraspError);
  F(4) = 0;
  t(1) = inf;
  EXPECT_THROW(grasp.solve(F, t, tau, f, m), GraspError);
}

TEST(GraspMatrixDegenerate, UpdateIntoDegenerateGeometryRaisesAndNeverNaN) {
  GraspLayout<3> layout;
  layout.p_W << 0, 1, 0, 0, 0, 1, 0, 0, 0;
  GraspMatrix<3> grasp(layout);
  GraspMatrix<3>::Points collinear;
  collinear << 0, 1, 2, 0, 0, 0, 0, 0, 0;
  EXPECT_THROW(grasp.update(collinear, Eigen::Vector3d::Zero()), GraspError);
  // Rejected geometry is never used: queries throw until a good update().
  Eigen::Matrix<double, 9, 1> f = Eigen::Matrix<double, 9, 1>::Ones(), m;
  EXPECT_THROW(grasp.tensions(f), GraspError);
  EXPECT_THROW(grasp.solve(Eigen::Matrix<double, 6, 1>::Zero(), Eigen::Vector3d::Zero(),
                           Eigen::Matrix<double, 9, 1>::Zero(), f, m),
               GraspError);
  EXPECT_THROW(grasp.G(), GraspError);
  grasp.update(layout.p_W, Eigen::Vector3d::Zero());
  EXPECT_TRUE(grasp.tensions(f).allFinite());
  // A non-finite input is refused before anything changes: the old geometry stays usable.
  GraspMatrix<3>::Points bad = layout.p_W;
  bad(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(grasp.update(bad, Eigen::Vector3d::Zero()), GraspError);
  EXPECT_TRUE(grasp.tensions(f).allFinite());
}

TEST(GraspMatrixDegenerate, WrongSizesAtEntryPoints) {
  Layout layout = randomLayout(*std::make_unique<std::mt19937_64>(1), 4);
  const Grasp grasp(layout);
  Eigen::VectorXd f, m;
  EXPECT_THROW(grasp.solve(Eigen::Matrix<double, 6, 1>::Zero(), Eigen::VectorXd::Zero(5),
                           Eigen::VectorXd::Zero(12), f, m),
               GraspError);
  EXPECT_THROW(grasp.tensions(Eigen::VectorXd::Zero(11)), GraspError);
  EXPECT_THROW(Grasp(layoutOf({Eigen::Vector3d::Zero()})), GraspError);
}

}  // namespace
}  // namespace coopmanip::grasp
