// adastab/identify/ar_fit.hpp -- batch least-squares AR fit and FPE order selection.
//
// Thesis Sec. 3.1, Algorithm 3.1 lines 8-17, Eqs. (3.10)-(3.16), (3.19).
//
// fit_ar(z, n): the window z = [z_0 ... z_{N-1}] (oldest first) gives the
// equations  z_k = [z_{k-1} ... z_{k-n}] theta,  k = n .. N-1  (Eq. (3.12)),
// M = N - n of them. theta minimises the residual sum of squares R_LSE.
// Instead of the pseudoinverse of the normal matrix H (Eqs. (3.13)-(3.15);
// thesis-notes item 1) the data matrix itself is factored by a complete
// orthogonal decomposition: accurate to ~eps cond(X) rather than eps cond(X)^2,
// and rank-revealing, so a rank-deficient window (constant, zero, a pure
// sinusoid at order >= 3) gives the minimum-norm solution and a flag, never NaN.
//
// fit_ar_fpe(z, n_max): every order n = 1..n_max is fitted on the SAME
// equations k = n_max .. N-1 (M = N - n_max), so that the criteria compare
// like with like (thesis-notes item 2), and Akaike's final prediction error
//     FPE_n = sigma2_n (M + n) / (M - n),   sigma2_n = R_LSE,n / M
// replaces Eq. (3.19) (whose R_LSE is a sum over an order-dependent range).
// Selection: the lowest FPE among the orders whose regressor matrix has full
// numerical rank (orders 1..max_valid_order; an order above a rank-deficient
// one cannot be better determined); FPE values closer than
// tie_tolerance * mean(z_k^2) count as ties and ties go to the lowest order,
// so rounding noise on an exact fit cannot promote a higher order.
//
// Scale: the window is multiplied by an exact power of two 2^-e (e from the
// largest |z|) before anything is squared, so magnitudes from ~1e-300 to
// ~1e300 neither overflow nor underflow; theta is scale-free and sigma2/FPE
// are scaled back (they overflow to +inf only if the true value exceeds the
// largest Scalar, e.g. |z| ~ 1e200 in double; selection is unaffected).
//
// Preconditions / @throws (adastab::InvalidArgument, message names the argument):
//  * order < 1 or n_max < 1                               -> "order" / "n_max"
//  * fit_ar: z.size() < order + 1 (Eq. (3.16))            -> "z"
//  * fit_ar_fpe: z.size() < 2 n_max + 1 (needs M > n_max
//    equations so that every FPE is finite)               -> "z"
//  * a NaN/Inf sample                                     -> "z"
// A window whose lag-1 regressor is identically zero (e.g. all zeros) is not an
// error: fit_ar_fpe returns ArStatus::zero_model, AR(1) with theta = 0.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/identify/companion.hpp"

namespace adastab {
namespace identify {

/// Outcome of an FPE-selected fit (batch or sliding).
enum class ArStatus {
  not_ready,     ///< sliding identifier: fewer than S_min samples, no model
  ok,            ///< every order 1..n_max had full rank
  rank_limited,  ///< orders above max_valid_order were rank deficient and excluded
  zero_model,    ///< lag-1 regressor identically zero: AR(1), theta = 0 (z~ = 0)
};

/// Default relative rank tolerance tau: a lag column whose component
/// orthogonal to the previous lags is below tau times its norm counts as
/// dependent. tau^2 = 1000 eps keeps the decision above the rounding level of
/// the normal equations used by the sliding identifier, so batch and sliding
/// decide alike (double: tau ~ 4.7e-7).
template <typename Scalar>
Scalar default_rank_tolerance() {
  using std::sqrt;
  return sqrt(Scalar(1000) * std::numeric_limits<Scalar>::epsilon());
}

template <typename Scalar>
struct ArFitOptions {
  /// Relative rank tolerance (see default_rank_tolerance).
  Scalar rank_tolerance = default_rank_tolerance<Scalar>();
  /// FPE values within tie_tolerance * mean square of the target are ties.
  Scalar tie_tolerance = Scalar(1000) * std::numeric_limits<Scalar>::epsilon();
};

/// Result of fit_ar.
template <typename Scalar>
struct ArFit {
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> theta;  ///< Eq. (3.11), size = order
  Scalar sigma2 = Scalar(0);  ///< R_LSE / M, mean squared one-step residual
  Eigen::Index equations = 0;  ///< M = N - order
  Eigen::Index rank = 0;       ///< numerical rank of the M x order data matrix
  bool rank_deficient = false; ///< rank < order: theta is the minimum-norm solution
};

/// Result of fit_ar_fpe.
template <typename Scalar>
struct ArFpeFit {
  ArStatus status = ArStatus::ok;
  Eigen::Index order = 0;                          ///< selected order
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> theta;  ///< size = order
  Scalar sigma2 = Scalar(0);                       ///< of the selected order
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> fpe;    ///< FPE_n, n = 1..n_max; +inf if excluded
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> sigma2_per_order;  ///< +inf if excluded
  Eigen::Index equations = 0;                      ///< M = N - n_max (common range)
  Eigen::Index max_valid_order = 0;                ///< largest full-rank order
  Scalar spectral_radius = Scalar(0);              ///< rho(A_z) of the selected model
};

namespace detail {

/// Exponent e with max|z| * 2^-e in [0.5, 1); 0 for an all-zero window.
template <typename Derived>
int scale_exponent(const Eigen::MatrixBase<Derived>& z) {
  using Scalar = typename Derived::Scalar;
  const Scalar m = z.size() ? z.cwiseAbs().maxCoeff() : Scalar(0);
  if (m == Scalar(0)) return 0;
  int e = 0;
  (void)std::frexp(m, &e);
  return e;
}

template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, Eigen::Dynamic, 1> scaled_copy(
    const Eigen::MatrixBase<Derived>& z, int e) {
  using Scalar = typename Derived::Scalar;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> w(z.size());
  const auto v = z.reshaped();
  for (Eigen::Index i = 0; i < w.size(); ++i) w(i) = std::ldexp(v(i), -e);
  return w;
}

/// Data matrix with lag columns 1..n for equations k = first .. N-1.
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> lag_matrix(
    const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& w, Eigen::Index first, Eigen::Index n) {
  const Eigen::Index M = w.size() - first;
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> X(M, n);
  for (Eigen::Index j = 0; j < n; ++j) X.col(j) = w.segment(first - 1 - j, M);
  return X;
}

template <typename Derived>
void require_samples(const Eigen::MatrixBase<Derived>& z) {
  if (z.rows() != 1 && z.cols() != 1 && z.size() != 0)
    throw DimensionError("z", "must be a vector (is " + adastab::detail::dims(z.rows(), z.cols()) + ")");
  require_finite("z", z);
}

}  // namespace detail

/// Least-squares AR(order) fit of the window z (oldest first), Eqs. (3.12)-(3.15).
/// @throws InvalidArgument ("order" < 1, "z" shorter than order + 1 or non-finite),
///   DimensionError ("z" not a vector).
template <typename Derived>
ArFit<typename Derived::Scalar> fit_ar(
    const Eigen::MatrixBase<Derived>& z, Eigen::Index order,
    const ArFitOptions<typename Derived::Scalar>& options = {}) {
  using Scalar = typename Derived::Scalar;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  if (order < 1) throw InvalidArgument("order", "must be >= 1");
  detail::require_samples(z);
  if (z.size() < order + 1)
    throw InvalidArgument("z", "must have at least order + 1 samples (Eq. (3.16))");
  const int e = detail::scale_exponent(z);
  const auto w = detail::scaled_copy(z, e);
  const Eigen::Index M = w.size() - order;
  ArFit<Scalar> r;
  r.equations = M;
  const Matrix X = detail::lag_matrix(w, order, order);
  const auto y = w.tail(M);
  Eigen::CompleteOrthogonalDecomposition<Matrix> cod(X.rows(), X.cols());
  cod.setThreshold(options.rank_tolerance);
  cod.compute(X);
  r.rank = X.isZero(0) ? 0 : cod.rank();
  r.rank_deficient = r.rank < order;
  if (r.rank == 0) {
    r.theta = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>::Zero(order);
  } else {
    r.theta = cod.solve(y);
  }
  const Scalar sse = (y - X * r.theta).squaredNorm();
  r.sigma2 = std::ldexp(sse / Scalar(M), 2 * e);
  return r;
}

/// Fits orders 1..n_max on the common equations k = n_max..N-1 and selects by
/// Akaike's FPE (Eq. (3.19), thesis-notes item 2), ties -> lowest order.
/// @throws InvalidArgument ("n_max" < 1, "z" shorter than 2 n_max + 1 or
///   non-finite), DimensionError ("z" not a vector).
template <typename Derived>
ArFpeFit<typename Derived::Scalar> fit_ar_fpe(
    const Eigen::MatrixBase<Derived>& z, Eigen::Index n_max,
    const ArFitOptions<typename Derived::Scalar>& options = {}) {
  using Scalar = typename Derived::Scalar;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  if (n_max < 1) throw InvalidArgument("n_max", "must be >= 1");
  detail::require_samples(z);
  if (z.size() < 2 * n_max + 1)
    throw InvalidArgument("z", "must have at least 2*n_max + 1 samples (M = N - n_max > n_max "
                               "equations for every FPE to be finite)");
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  const int e = detail::scale_exponent(z);
  const Vector w = detail::scaled_copy(z, e);
  const Eigen::Index M = w.size() - n_max;
  const Matrix X = detail::lag_matrix(w, n_max, n_max);
  const Vector y = w.tail(M);
  const Scalar mean_sq = y.squaredNorm() / Scalar(M);

  ArFpeFit<Scalar> r;
  r.equations = M;
  r.fpe = Vector::Constant(n_max, inf);
  r.sigma2_per_order = Vector::Constant(n_max, inf);
  Eigen::Index best = 0;
  Vector best_theta;
  Scalar best_fpe = inf;
  Eigen::CompleteOrthogonalDecomposition<Matrix> cod(M, n_max);
  cod.setThreshold(options.rank_tolerance);
  for (Eigen::Index n = 1; n <= n_max; ++n) {
    const auto Xn = X.leftCols(n);
    if (Xn.col(n - 1).isZero(0)) break;  // COD of a zero column reports rank 1 spuriously
    cod.compute(Xn);
    if (cod.rank() < n) break;  // rank deficient: this and all higher orders excluded
    Vector theta = cod.solve(y);
    const Scalar s2 = (y - Xn * theta).squaredNorm() / Scalar(M);
    const Scalar fpe = s2 * Scalar(M + n) / Scalar(M - n);
    r.sigma2_per_order(n - 1) = std::ldexp(s2, 2 * e);
    r.fpe(n - 1) = std::ldexp(fpe, 2 * e);
    r.max_valid_order = n;
    if (best == 0 || fpe < best_fpe - options.tie_tolerance * mean_sq) {
      best = n;
      best_fpe = fpe;
      best_theta = std::move(theta);
    }
  }
  if (best == 0) {
    r.status = ArStatus::zero_model;
    r.order = 1;
    r.theta = Vector::Zero(1);
    r.sigma2 = std::ldexp(mean_sq, 2 * e);
    r.spectral_radius = Scalar(0);
    return r;
  }
  r.status = r.max_valid_order < n_max ? ArStatus::rank_limited : ArStatus::ok;
  r.order = best;
  r.theta = std::move(best_theta);
  r.sigma2 = r.sigma2_per_order(best - 1);
  r.spectral_radius = ar_spectral_radius(r.theta);
  return r;
}

}  // namespace identify
}  // namespace adastab
