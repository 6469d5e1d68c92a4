// The controller's fixed-size 6 x 6 factor against Eigen's LLT: the same solutions on well and badly
// conditioned inertias, and the same refusals (not positive definite, not finite).

#include "coopmanip/model/cholesky6.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <limits>
#include <random>

namespace {

using coopmanip::model::Cholesky6;
using coopmanip::model::Matrix6;
using coopmanip::model::Vector6;

// A random symmetric positive definite matrix with eigenvalues spread log-evenly over [1, cond].
Matrix6 spd(std::mt19937& rng, double cond) {
  std::normal_distribution<double> normal;
  Matrix6 X;
  for (int i = 0; i < 36; ++i) X.data()[i] = normal(rng);
  const Matrix6 Q = Eigen::HouseholderQR<Matrix6>(X).householderQ();
  Vector6 eig;
  for (int i = 0; i < 6; ++i) eig[i] = std::pow(cond, i / 5.0);
  return Q * eig.asDiagonal() * Q.transpose();
}

TEST(Cholesky6, SolvesAsEigensLLTDoes) {
  std::mt19937 rng(11);
  for (const double cond : {1.0, 1e3, 1e8}) {
    for (int trial = 0; trial < 50; ++trial) {
      const Matrix6 A = spd(rng, cond);
      const Vector6 b = Vector6::Random();
      const Cholesky6 factor(A);
      ASSERT_EQ(factor.info(), Eigen::Success);
      const Vector6 x = factor.solve(b);
      const Vector6 expected = Eigen::LLT<Matrix6>(A).solve(b);
      EXPECT_LT((x - expected).norm(), 1e-15 * cond * (1.0 + expected.norm())) << "cond " << cond;
      EXPECT_LT((A * x - b).norm(), 1e-13 * cond * b.norm()) << "cond " << cond;
    }
  }
}

TEST(Cholesky6, ReadsOnlyTheLowerTriangle) {
  std::mt19937 rng(12);
  const Matrix6 A = spd(rng, 10.0);
  Matrix6 lower = A;
  lower.triangularView<Eigen::StrictlyUpper>().setConstant(1e6);
  const Vector6 b = Vector6::Random();
  EXPECT_LT((Cholesky6(lower).solve(b) - Cholesky6(A).solve(b)).norm(), 1e-14);
}

TEST(Cholesky6, RefusesWhatIsNotPositiveDefinite) {
  EXPECT_EQ(Cholesky6().info(), Eigen::InvalidInput);
  std::mt19937 rng(13);
  Matrix6 A = spd(rng, 10.0);
  Eigen::SelfAdjointEigenSolver<Matrix6> eig(A);
  Vector6 values = eig.eigenvalues();
  values[2] = -0.5;  // one direction with negative inertia
  const Matrix6 indefinite = eig.eigenvectors() * values.asDiagonal() * eig.eigenvectors().transpose();
  EXPECT_EQ(Cholesky6(indefinite).info(), Eigen::NumericalIssue);
  EXPECT_EQ(Cholesky6(Matrix6::Zero()).info(), Eigen::NumericalIssue);  // a singular arm
  A(4, 4) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(Cholesky6(A).info(), Eigen::NumericalIssue);
  EXPECT_EQ(Cholesky6(Matrix6::Identity()).info(), Eigen::Success);  // and it recovers
}

}  // namespace
