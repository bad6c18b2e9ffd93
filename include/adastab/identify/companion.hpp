// adastab/identify/companion.hpp -- state-space realisation of an AR model.
//
// Thesis Eqs. (3.17)-(3.18): the AR model (3.10)
//     z(k+1) = theta_1 z(k) + theta_2 z(k-1) + ... + theta_n z(k-n+1)
// is realised in companion form
//     A_z = [ theta'           ]     C_z = e_1' = [1 0 ... 0],
//           [ I_{n-1}   0      ]     x_z0 = [z(t_i), z(t_{i-1}), ..., z(t_{i-n+1})]'
// (first row theta', identity on the sub-diagonal). The state is the n latest
// measurements, newest first, so no observer is needed (thesis, below (3.18)).
//
// The spectral radius of A_z is what the alpha shift (Sec. 3.3, Eqs. (3.37)ff)
// and the Lyapunov law (Sec. 3.4) consume. A_z is already upper Hessenberg, so
// the Hessenberg reduction is skipped and the real Schur QR iteration runs on
// A_z directly (CompanionSpectralRadius); it never allocates after
// construction, which the sliding identifier relies on.
//
// continuous_generator(A_z, h): the continuous-time interpretation of the
// discrete AR model, the real F with expm(F h) = A_z (principal logarithm).
// It exists and is unique only if no eigenvalue of A_z lies on the closed
// negative real axis (in particular A_z must be nonsingular, i.e. theta_n != 0);
// otherwise NotWellPosedError is thrown -- the caller keeps the discrete model.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include <unsupported/Eigen/MatrixFunctions>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"

namespace adastab {
namespace identify {

/// Companion matrix A_z of Eq. (3.18) (n = theta.size() >= 1).
/// @throws DimensionError if theta is empty; InvalidArgument if not finite.
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, Eigen::Dynamic, Eigen::Dynamic> companion_matrix(
    const Eigen::MatrixBase<Derived>& theta) {
  using Scalar = typename Derived::Scalar;
  if (theta.size() < 1) throw DimensionError("theta", "must not be empty");
  require_finite("theta", theta);
  const Eigen::Index n = theta.size();
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> A =
      Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>::Zero(n, n);
  A.row(0) = theta.reshaped().transpose();
  if (n > 1) A.bottomLeftCorner(n - 1, n - 1).setIdentity();
  return A;
}

/// Output row C_z = e_1' of Eq. (3.18).
/// @throws InvalidArgument if n < 1.
template <typename Scalar>
Eigen::Matrix<Scalar, 1, Eigen::Dynamic> companion_output(Eigen::Index n) {
  if (n < 1) throw InvalidArgument("n", "must be >= 1");
  Eigen::Matrix<Scalar, 1, Eigen::Dynamic> C = Eigen::Matrix<Scalar, 1, Eigen::Dynamic>::Zero(n);
  C(0) = Scalar(1);
  return C;
}

/// Initial state x_z0 of Eq. (3.18) from a window `z` stored oldest first:
/// [z_last, z_last-1, ..., z_last-n+1] (newest first).
/// @throws InvalidArgument if n < 1 or z has fewer than n samples.
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, Eigen::Dynamic, 1> companion_state(
    const Eigen::MatrixBase<Derived>& z, Eigen::Index n) {
  if (n < 1) throw InvalidArgument("n", "must be >= 1");
  if (z.size() < n) throw InvalidArgument("z", "must have at least n samples");
  const auto v = z.reshaped();
  return v.tail(n).reverse();
}

/// Spectral radius of an upper Hessenberg companion matrix without
/// allocation: one RealSchur per order, sized at construction.
template <typename Scalar>
class CompanionSpectralRadius {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

  explicit CompanionSpectralRadius(Eigen::Index n_max) {
    if (n_max < 1) throw InvalidArgument("n_max", "must be >= 1");
    for (Eigen::Index n = 1; n <= n_max; ++n) {
      schur_.emplace_back(n);
      companion_.push_back(Matrix::Zero(n, n));
      if (n > 1) companion_.back().bottomLeftCorner(n - 1, n - 1).setIdentity();
    }
  }

  Eigen::Index max_order() const { return static_cast<Eigen::Index>(schur_.size()); }

  /// rho(A_z(theta)), theta.size() in [1, max_order()]. `exact` is set false
  /// when the QR iteration did not converge; the value is then the upper
  /// bound ||A_z||_inf = max(1, sum |theta_i|) (never NaN for finite theta).
  template <typename Derived>
  Scalar operator()(const Eigen::MatrixBase<Derived>& theta, bool* exact = nullptr) {
    using std::abs;
    using std::sqrt;
    const Eigen::Index n = theta.size();
    if (n < 1 || n > max_order()) throw DimensionError("theta", "size must be in [1, n_max]");
    if (exact) *exact = true;
    if (n == 1) return abs(theta(0));
    Matrix& A = companion_[static_cast<std::size_t>(n - 1)];
    A.row(0) = theta.reshaped().transpose();
    auto& rs = schur_[static_cast<std::size_t>(n - 1)];
    rs.computeFromHessenberg(A, A, false);
    if (rs.info() != Eigen::Success) {
      if (exact) *exact = false;
      return std::max(Scalar(1), theta.cwiseAbs().sum());
    }
    const Matrix& T = rs.matrixT();
    Scalar rho(0);
    for (Eigen::Index i = 0; i < n;) {
      if (i == n - 1 || T(i + 1, i) == Scalar(0)) {
        rho = std::max(rho, abs(T(i, i)));
        ++i;
      } else {
        // Same 2x2 block formula as Eigen::EigenSolver (complex pair).
        const Scalar p = Scalar(0.5) * (T(i, i) - T(i + 1, i + 1));
        const Scalar z = sqrt(abs(p * p + T(i + 1, i) * T(i, i + 1)));
        const Scalar re = T(i + 1, i + 1) + p;
        rho = std::max(rho, std::hypot(re, z));
        i += 2;
      }
    }
    return rho;
  }

 private:
  std::vector<Eigen::RealSchur<Matrix>> schur_;
  std::vector<Matrix> companion_;
};

/// Spectral radius of the companion matrix of theta (Eq. (3.18)): the largest
/// modulus of the roots of lambda^n - theta_1 lambda^(n-1) - ... - theta_n.
/// @throws DimensionError if theta is empty; InvalidArgument if not finite.
template <typename Derived>
typename Derived::Scalar ar_spectral_radius(const Eigen::MatrixBase<Derived>& theta) {
  using Scalar = typename Derived::Scalar;
  if (theta.size() < 1) throw DimensionError("theta", "must not be empty");
  require_finite("theta", theta);
  CompanionSpectralRadius<Scalar> sr(theta.size());
  return sr(theta);
}

/// Continuous generator F with expm(F h) = A (principal matrix logarithm
/// divided by h): the continuous-time reading of a discrete disturbance model
/// needed where Sec. 3.4 works in continuous time.
/// @throws DimensionError if A is not square/empty; InvalidArgument if A is
///   not finite or h is not finite and > 0; NotWellPosedError if A has an
///   eigenvalue on the closed negative real axis (zero included), where no
///   real principal logarithm exists.
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, Eigen::Dynamic, Eigen::Dynamic> continuous_generator(
    const Eigen::MatrixBase<Derived>& A, typename Derived::Scalar h) {
  using Scalar = typename Derived::Scalar;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using std::abs;
  require_square("A", A);
  require_finite("A", A);
  require_positive("h", h);
  const Matrix Ad = A;
  Eigen::EigenSolver<Matrix> es(Ad, false);
  if (es.info() != Eigen::Success)
    throw NumericalError("continuous_generator: eigenvalues of A did not converge");
  const Scalar norm = std::max(Ad.cwiseAbs().rowwise().sum().maxCoeff(),
                               std::numeric_limits<Scalar>::min());
  // An eigenvalue counts as "on the axis" within the accuracy eigenvalues are
  // computed to (~ n eps ||A||); a nearly-negative real pair would produce a
  // logarithm with a huge, meaningless imaginary-frequency content anyway.
  const Scalar tol = Scalar(100) * Scalar(Ad.rows()) * std::numeric_limits<Scalar>::epsilon() * norm;
  for (Eigen::Index i = 0; i < Ad.rows(); ++i) {
    const std::complex<Scalar> l = es.eigenvalues()(i);
    if (abs(l.imag()) <= tol && l.real() <= tol)
      throw NotWellPosedError("A", "has an eigenvalue on the closed negative real axis (or zero); "
                                   "no real principal logarithm exists");
  }
  Matrix F = Ad.log();
  if (!F.allFinite()) throw NumericalError("continuous_generator: matrix logarithm is not finite");
  return F / h;
}

}  // namespace identify
}  // namespace adastab
