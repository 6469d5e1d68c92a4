#pragma once

// The Cholesky factor of a symmetric positive definite 6 x 6 matrix (an arm's inverse operational-space
// inertia Lambda^-1 = J A^-1 J^T), with the interface of Eigen::LLT that the controller uses: compute, info,
// solve. Every loop has a fixed trip count and is unrolled: Eigen's LLT runs its fixed-size 6 x 6 through
// the dynamic-size kernels, three times slower (the controller factors one per arm and solves with it every
// cycle). Allocates nothing.

#include <Eigen/Core>
#include <cmath>

#include "coopmanip/model/robot_model.hpp"

namespace coopmanip::model {

class Cholesky6 {
 public:
  Cholesky6() = default;
  explicit Cholesky6(const Matrix6& A) { compute(A); }

  /// Factors A = L L^T (A's lower triangle is read). A pivot that is not positive (A not positive
  /// definite, or not finite) makes info() Eigen::NumericalIssue.
  Cholesky6& compute(const Matrix6& A) {
    bool ok = true;
#pragma GCC unroll 6
    for (int j = 0; j < 6; ++j) {
      double pivot = A(j, j);
#pragma GCC unroll 6
      for (int k = 0; k < j; ++k) pivot -= L_[j][k] * L_[j][k];
      if (!(pivot > 0.0)) ok = false;
      const double inv = 1.0 / std::sqrt(pivot);
      L_[j][j] = inv;  // the diagonal holds 1 / L_jj: the solves multiply instead of dividing
#pragma GCC unroll 6
      for (int i = j + 1; i < 6; ++i) {
        double v = A(i, j);
#pragma GCC unroll 6
        for (int k = 0; k < j; ++k) v -= L_[i][k] * L_[j][k];
        L_[i][j] = v * inv;
      }
    }
    info_ = ok ? Eigen::Success : Eigen::NumericalIssue;
    return *this;
  }

  Eigen::ComputationInfo info() const { return info_; }

  /// A^-1 b.
  Vector6 solve(const Vector6& b) const {
    Vector6 x;
#pragma GCC unroll 6
    for (int i = 0; i < 6; ++i) {  // L z = b
      double v = b[i];
#pragma GCC unroll 6
      for (int k = 0; k < i; ++k) v -= L_[i][k] * x[k];
      x[i] = v * L_[i][i];
    }
#pragma GCC unroll 6
    for (int i = 5; i >= 0; --i) {  // L^T x = z
      double v = x[i];
#pragma GCC unroll 6
      for (int k = i + 1; k < 6; ++k) v -= L_[k][i] * x[k];
      x[i] = v * L_[i][i];
    }
    return x;
  }

 private:
  double L_[6][6] = {};  // lower triangle, 1 / L_jj on the diagonal
  Eigen::ComputationInfo info_ = Eigen::InvalidInput;
};

}  // namespace coopmanip::model
