// adastab/identify/ar_fit.hpp -- batch least-squares AR fit and FPE order selection.
//
// Thesis Sec. 3.1, Algorithm 3.1 lines 8-17, Eqs. (3.10)-(3.16), (3.19).
//
// fit_ar(z, n): the window z = [z_0 ... z_{N-1}] (oldest first) gives the
// equations  z_k = [z_{k-1} ... z_{k-n}] theta,  k = n .. N-1  (Eq. (3.12)),
// M = N - n of them. theta minimises the residual sum of squares R_LSE.
// Instead of the pseudoinverse of the normal matrix H (Eqs. (3.13)-(3.15);
// docs/interpretations.md#ar-least-squares) the data matrix itself is factored by a complete
// orthogonal decomposition: accurate to ~eps cond(X) rather than eps cond(X)^2,
// and rank-revealing, so a rank-deficient window (constant, zero, a pure
// sinusoid at order >= 3) gives the minimum-norm solution and a flag, never NaN.
//
// fit_ar_fpe(z, n_max): every order n = 1..n_max is fitted on the SAME
// equations k = n_max .. N-1 (M = N - n_max), so that the criteria compare
// like with like (docs/interpretations.md#fpe-order-selection), and Akaike's final prediction error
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

/// Throws DimensionError "z" unless z is a vector (or empty).
template <typename Derived>
void require_vector_shape(const Eigen::MatrixBase<Derived>& z) {
  if (z.rows() != 1 && z.cols() != 1 && z.size() != 0)
    throw DimensionError("z", "must be a vector (is " + adastab::detail::dims(z.rows(), z.cols()) + ")");
}

/// The implementations behind fit_ar / fit_ar_fpe on the Scalar type
/// (identify/ar_fit_impl.hpp; the double instantiations are compiled once, in
/// src/identify/ar_fit.cpp). z is the window as a column (the shape is
/// checked by the public templates); same preconditions and results.
template <typename Scalar>
ArFit<Scalar> fit_ar(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& z, Eigen::Index order,
                     const ArFitOptions<Scalar>& options);
template <typename Scalar>
ArFpeFit<Scalar> fit_ar_fpe(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& z,
                            Eigen::Index n_max, const ArFitOptions<Scalar>& options);

}  // namespace detail

/// Least-squares AR(order) fit of the window z (oldest first), Eqs. (3.12)-(3.15).
/// @throws InvalidArgument ("order" < 1, "z" shorter than order + 1 or non-finite),
///   DimensionError ("z" not a vector).
template <typename Derived>
ArFit<typename Derived::Scalar> fit_ar(
    const Eigen::MatrixBase<Derived>& z, Eigen::Index order,
    const ArFitOptions<typename Derived::Scalar>& options = {}) {
  if (order < 1) throw InvalidArgument("order", "must be >= 1");
  detail::require_vector_shape(z);
  return detail::fit_ar<typename Derived::Scalar>(detail::as_vector(z), order, options);
}

/// Fits orders 1..n_max on the common equations k = n_max..N-1 and selects by
/// Akaike's FPE (Eq. (3.19), docs/interpretations.md#fpe-order-selection), ties -> lowest order.
/// @throws InvalidArgument ("n_max" < 1, "z" shorter than 2 n_max + 1 or
///   non-finite), DimensionError ("z" not a vector).
template <typename Derived>
ArFpeFit<typename Derived::Scalar> fit_ar_fpe(
    const Eigen::MatrixBase<Derived>& z, Eigen::Index n_max,
    const ArFitOptions<typename Derived::Scalar>& options = {}) {
  if (n_max < 1) throw InvalidArgument("n_max", "must be >= 1");
  detail::require_vector_shape(z);
  return detail::fit_ar_fpe<typename Derived::Scalar>(detail::as_vector(z), n_max, options);
}

}  // namespace identify
}  // namespace adastab

#include "adastab/identify/ar_fit_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace identify {
namespace detail {
extern template ArFit<double> fit_ar<double>(const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Index,
                                             const ArFitOptions<double>&);
extern template ArFpeFit<double> fit_ar_fpe<double>(const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Index,
                                                    const ArFitOptions<double>&);
}  // namespace detail
}  // namespace identify
}  // namespace adastab
