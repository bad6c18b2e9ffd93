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
    require_finite(name, A);
    require_square(name, A);
    Eigen::RealSchur<Matrix> rs(A.rows());
    rs.compute(A.derived(), /*computeU=*/true);
    if (rs.info() != Eigen::Success)
      throw NumericalError(std::string("real Schur factorisation of '") + name +
                           "' did not converge (QR iteration cap reached)");
    U_ = rs.matrixU();
    T_ = rs.matrixT();
    norm_ = T_.norm();  // = ||A||_F, orthogonal invariance
    partition(name);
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
  RealSchurFactor transposed() const {
    RealSchurFactor r;
    const Eigen::Index n = size();
    r.U_ = U_.rowwise().reverse();
    r.T_ = T_.transpose().reverse();
    r.norm_ = norm_;
    r.eig_ = eig_.reverse();
    r.starts_.resize(starts_.size());
    const std::size_t nb = starts_.size() - 1;
    for (std::size_t k = 0; k <= nb; ++k) r.starts_[k] = n - starts_[nb - k];
    return r;
  }

 private:
  RealSchurFactor() = default;

  void partition(const char* name) {
    using std::abs;
    using std::sqrt;
    const Eigen::Index n = T_.rows();
    starts_.clear();
    eig_.resize(n);
    Eigen::Index i = 0;
    while (i < n) {
      starts_.push_back(i);
      if (i + 1 < n && T_(i + 1, i) != Scalar(0)) {
        if (i + 2 < n && T_(i + 2, i + 1) != Scalar(0))
          throw NumericalError(std::string("real Schur form of '") + name +
                               "' is not quasi-triangular (consecutive subdiagonal entries)");
        const Scalar a = T_(i, i), b = T_(i, i + 1), c = T_(i + 1, i), d = T_(i + 1, i + 1);
        const Scalar mid = (a + d) / Scalar(2);
        const Scalar p = (a - d) / Scalar(2);
        const Scalar disc = p * p + b * c;
        if (disc < Scalar(0)) {
          const Scalar im = sqrt(-disc);
          eig_(i) = Complex(mid, im);
          eig_(i + 1) = Complex(mid, -im);
        } else {  // real pair left in a 2x2 block: still solved as a block
          const Scalar s = sqrt(disc);
          eig_(i) = Complex(mid + s, Scalar(0));
          eig_(i + 1) = Complex(mid - s, Scalar(0));
        }
        i += 2;
      } else {
        eig_(i) = Complex(T_(i, i), Scalar(0));
        i += 1;
      }
    }
    starts_.push_back(n);
  }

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
