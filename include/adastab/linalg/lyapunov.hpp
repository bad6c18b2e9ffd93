// adastab/linalg/lyapunov.hpp -- continuous-time Lyapunov equation.
//
//   solve_lyapunov(A, Q):  A' X + X A + Q = 0      (A n x n, Q = Q' n x n)
//
// Algorithm: Bartels & Stewart, Comm. ACM 15(9), 1972, applied to the
// Sylvester equation A' X + X (A) = -Q. Only one Schur form is computed: from
// A = U T U' and the reversal permutation P, A' = (U P)(P T' P)(U P)' with
// P T' P upper quasi-triangular (RealSchurFactor::transposed()), so the sweep
// of sylvester.hpp runs on (P T' P, T) at the cost of a copy. The result is
// symmetrised, (X + X') / 2: the exact solution is symmetric and the sweep
// treats the two triangles independently.
//
// Uniqueness: the operator X -> A' X + X A is singular iff lambda_i(A) +
// lambda_j(A) = 0 for some i, j (an eigenvalue on the imaginary axis, or a pair
// mirrored across it); checked with |lambda_i + lambda_j| <= 100 eps 2 ||A||_F
// and by a pivot test on each small diagonal block system (see sylvester.hpp).
// A stable A (all Re lambda < 0) gives a unique X, positive semidefinite when
// Q is.
//
// Preconditions: A square and non-empty, Q n x n and symmetric (relative
// tolerance sqrt(eps) in the Frobenius norm), all entries finite.
// @throws adastab::InvalidArgument   "A" or "Q" has a NaN/Inf entry, or "Q" is not symmetric.
// @throws adastab::DimensionError    "A" not square/empty, or "Q" not n x n.
// @throws adastab::NotWellPosedError "A": lambda_i + lambda_j ~ 0 (no unique solution).
// @throws adastab::NumericalError    the Schur factorisation of A did not converge.
#pragma once

#include <Eigen/Dense>
#include <type_traits>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/linalg/schur.hpp"
#include "adastab/linalg/sylvester.hpp"

namespace adastab {
namespace linalg {
namespace detail {
// The Scalar-typed solvers behind the public overloads below (argument checks
// included; bodies in linalg/lyapunov_impl.hpp, double compiled in
// src/linalg/lyapunov.cpp).
template <typename Scalar>
DenseMatrix<Scalar> solve_lyapunov(const RealSchurFactor<Scalar>& A, const MatrixRef<Scalar>& Q);
template <typename Scalar>
DenseMatrix<Scalar> solve_lyapunov(const MatrixRef<Scalar>& A, const MatrixRef<Scalar>& Q);
}  // namespace detail

/// Solves A' X + X A + Q = 0 reusing the Schur form of A.
template <typename Scalar, typename DQ>
detail::DenseMatrix<Scalar> solve_lyapunov(const RealSchurFactor<Scalar>& A, const Eigen::MatrixBase<DQ>& Q) {
  static_assert(std::is_same<typename DQ::Scalar, Scalar>::value, "Q must have the factor's Scalar");
  return detail::solve_lyapunov<Scalar>(A, Q);
}

/// Solves A' X + X A + Q = 0.
template <typename DA, typename DQ>
detail::DenseMatrix<typename DA::Scalar> solve_lyapunov(const Eigen::MatrixBase<DA>& A,
                                                        const Eigen::MatrixBase<DQ>& Q) {
  using Scalar = typename DA::Scalar;
  static_assert(std::is_same<typename DQ::Scalar, Scalar>::value, "A and Q must have the same Scalar");
  return detail::solve_lyapunov<Scalar>(A, Q);
}

}  // namespace linalg
}  // namespace adastab

#include "adastab/linalg/lyapunov_impl.hpp"  // bodies: other Scalar types instantiate implicitly
namespace adastab {
namespace linalg {
namespace detail {
extern template DenseMatrix<double> solve_lyapunov<double>(const RealSchurFactor<double>&, const MatrixRef<double>&);
extern template DenseMatrix<double> solve_lyapunov<double>(const MatrixRef<double>&, const MatrixRef<double>&);
}  // namespace detail
}  // namespace linalg
}  // namespace adastab
