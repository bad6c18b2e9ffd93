// adastab/linalg/schur.hpp -- a reusable real Schur factorisation A = U T U'.
//
// The Bartels-Stewart solvers (sylvester.hpp, lyapunov.hpp, stein.hpp) spend
// almost all their time reducing the operands to real Schur form; the
// quasi-triangular solve after that is cheap. The controllers solve many
// equations with one fixed operand (the closed-loop matrix of a cached gain),
// so the factorisation is an object of its own that they compute once and
// pass to every solve.
//
// T is upper quasi-triangular: 1x1 diagonal blocks for real eigenvalues and
// 2x2 blocks for complex-conjugate pairs. A 2x2 block starts at row i exactly
// when T(i+1, i) != 0; Eigen's RealSchur writes exact zeros where it deflates,
// so the test is an exact comparison, and the constructor verifies that no two
// consecutive subdiagonal entries are non-zero (a malformed form would make
// the block solves silently wrong).
//
// Preconditions: A square, non-empty, with finite entries.
// @throws adastab::InvalidArgument  A has a NaN/Inf entry.
// @throws adastab::DimensionError   A is not square or is empty.
// @throws adastab::NumericalError   Eigen's QR iteration did not converge, or
//                                   returned a form that is not quasi-triangular.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <type_traits>
#include <vector>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"

namespace adastab {
namespace linalg {

template <typename Scalar>
class RealSchurFactor {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Complex = std::complex<Scalar>;
  using ComplexVector = Eigen::Matrix<Complex, Eigen::Dynamic, 1>;

  /// Factors the square matrix `A`; `name` is the argument name used in the
  /// messages of the exceptions (the solvers pass "A" or "B").
  template <typename Derived>
  explicit RealSchurFactor(const Eigen::MatrixBase<Derived>& A, const char* name = "A") {
    static_assert(std::is_same<typename Derived::Scalar, Scalar>::value,
                  "RealSchurFactor<Scalar>: matrix scalar type must be Scalar");
    factor(A, name);
  }

  /// Order n of the factored matrix.
  Eigen::Index size() const { return T_.rows(); }
  /// Orthogonal factor: A = U T U'.
  const Matrix& U() const { return U_; }
  /// Upper quasi-triangular factor.
  const Matrix& T() const { return T_; }
  /// Frobenius norm of A (equal to that of T); the solvers scale their
  /// singularity tolerances with it.
  Scalar norm() const { return norm_; }
  /// Number of diagonal blocks of T.
  Eigen::Index block_count() const { return static_cast<Eigen::Index>(starts_.size()) - 1; }
  /// First row of diagonal block k (0 <= k < block_count()).
  Eigen::Index block_start(Eigen::Index k) const { return starts_[static_cast<std::size_t>(k)]; }
  /// Order (1 or 2) of diagonal block k.
  Eigen::Index block_size(Eigen::Index k) const {
    return starts_[static_cast<std::size_t>(k) + 1] - starts_[static_cast<std::size_t>(k)];
  }
  /// Eigenvalues of A in the order of the diagonal of T; a 2x2 block gives
  /// its pair at positions start, start + 1.
  const ComplexVector& eigenvalues() const { return eig_; }

  /// The factorisation of A' obtained without a new QR iteration: with the
  /// reversal permutation P, A' = (U P) (P T' P) (U P)' and P T' P is again
  /// upper quasi-triangular. Lyapunov and Stein equations need A' and A.
  RealSchurFactor transposed() const;

 private:
  RealSchurFactor() = default;

  /// Checks A (finite, square, non-empty), runs the QR iteration and
  /// partitions T (the body of the constructor).
  void factor(const Eigen::Ref<const Matrix>& A, const char* name);
  /// Finds the diagonal blocks of T and their eigenvalues; verifies the
  /// quasi-triangular structure.
  void partition(const char* name);

  Matrix U_;
  Matrix T_;
  Scalar norm_ = Scalar(0);
  ComplexVector eig_;
  std::vector<Eigen::Index> starts_;  // block starts plus the sentinel n
};

template <typename Derived>
RealSchurFactor(const Eigen::MatrixBase<Derived>&) -> RealSchurFactor<typename Derived::Scalar>;
template <typename Derived>
RealSchurFactor(const Eigen::MatrixBase<Derived>&, const char*)
    -> RealSchurFactor<typename Derived::Scalar>;

}  // namespace linalg
}  // namespace adastab

#include "adastab/linalg/schur_impl.hpp"  // bodies: other Scalar types instantiate implicitly
namespace adastab {
namespace linalg {
extern template class RealSchurFactor<double>;
}  // namespace linalg
}  // namespace adastab
