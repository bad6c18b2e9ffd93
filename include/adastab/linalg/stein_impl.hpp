#pragma once
// The bodies of the Stein solvers of linalg/stein.hpp.
#include "adastab/linalg/stein.hpp"

namespace adastab {
namespace linalg {
namespace detail {

template <typename Scalar>
DenseMatrix<Scalar> solve_stein(const RealSchurFactor<Scalar>& A, const MatrixRef<Scalar>& Q) {
  require_finite("Q", Q);
  require_size("Q", Q, A.size(), A.size());
  require_symmetric("Q", Q);
  static const EquationInfo info{"A", "A' X A - X + Q = 0", "A", "A"};
  const RealSchurFactor<Scalar> At = A.transposed();
  DenseMatrix<Scalar> X = bartels_stewart(At, A, Q, SpectrumCondition::product_one, info);
  return (X + X.transpose()) / Scalar(2);
}

template <typename Scalar>
DenseMatrix<Scalar> solve_stein(const MatrixRef<Scalar>& A, const MatrixRef<Scalar>& Q) {
  require_finite("A", A);
  require_square("A", A);
  require_finite("Q", Q);
  require_size("Q", Q, A.rows(), A.rows());
  require_symmetric("Q", Q);  // before the O(n^3) factorisation
  const RealSchurFactor<Scalar> fa(A, "A");
  return detail::solve_stein<Scalar>(fa, Q);
}

}  // namespace detail
}  // namespace linalg
}  // namespace adastab
