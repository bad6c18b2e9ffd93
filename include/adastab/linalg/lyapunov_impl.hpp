#pragma once
// The bodies of the Lyapunov solvers of linalg/lyapunov.hpp.
#include "adastab/linalg/lyapunov.hpp"

namespace adastab {
namespace linalg {
namespace detail {

template <typename Scalar>
DenseMatrix<Scalar> solve_lyapunov(const RealSchurFactor<Scalar>& A, const MatrixRef<Scalar>& Q) {
  require_finite("Q", Q);
  require_size("Q", Q, A.size(), A.size());
  require_symmetric("Q", Q);
  static const EquationInfo info{"A", "A' X + X A + Q = 0", "A", "A"};
  const RealSchurFactor<Scalar> At = A.transposed();
  DenseMatrix<Scalar> X = bartels_stewart(At, A, -Q, SpectrumCondition::sum_zero, info);
  return (X + X.transpose()) / Scalar(2);
}

template <typename Scalar>
DenseMatrix<Scalar> solve_lyapunov(const MatrixRef<Scalar>& A, const MatrixRef<Scalar>& Q) {
  require_finite("A", A);
  require_square("A", A);
  require_finite("Q", Q);
  require_size("Q", Q, A.rows(), A.rows());
  require_symmetric("Q", Q);  // before the O(n^3) factorisation
  const RealSchurFactor<Scalar> fa(A, "A");
  return detail::solve_lyapunov<Scalar>(fa, Q);
}

}  // namespace detail
}  // namespace linalg
}  // namespace adastab
