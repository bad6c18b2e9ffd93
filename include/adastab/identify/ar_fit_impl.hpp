#pragma once
// adastab/identify/ar_fit_impl.hpp -- the bodies of fit_ar() and fit_ar_fpe() (see ar_fit.hpp).

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <utility>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/identify/ar_fit.hpp"
#include "adastab/identify/companion.hpp"

namespace adastab {
namespace identify {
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

template <typename Scalar>
ArFit<Scalar> fit_ar(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& z, Eigen::Index order,
                     const ArFitOptions<Scalar>& options) {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  if (order < 1) throw InvalidArgument("order", "must be >= 1");
  require_finite("z", z);
  if (z.size() < order + 1)
    throw InvalidArgument("z", "must have at least order + 1 samples (Eq. (3.16))");
  const int e = scale_exponent(z);
  const auto w = scaled_copy(z, e);
  const Eigen::Index M = w.size() - order;
  ArFit<Scalar> r;
  r.equations = M;
  const Matrix X = lag_matrix(w, order, order);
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

template <typename Scalar>
ArFpeFit<Scalar> fit_ar_fpe(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& z,
                            Eigen::Index n_max, const ArFitOptions<Scalar>& options) {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  if (n_max < 1) throw InvalidArgument("n_max", "must be >= 1");
  require_finite("z", z);
  if (z.size() < 2 * n_max + 1)
    throw InvalidArgument("z", "must have at least 2*n_max + 1 samples (M = N - n_max > n_max "
                               "equations for every FPE to be finite)");
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  const int e = scale_exponent(z);
  const Vector w = scaled_copy(z, e);
  const Eigen::Index M = w.size() - n_max;
  const Matrix X = lag_matrix(w, n_max, n_max);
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
  r.spectral_radius = ar_spectral_radius<Scalar>(r.theta);
  return r;
}

}  // namespace detail
}  // namespace identify
}  // namespace adastab
