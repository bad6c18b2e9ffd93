// adastab/estimate/kalman.hpp -- steady-state discrete Kalman filter with
// known inputs and a measured disturbance (thesis Sec. 5.1 Eqs. (5.23)-(5.25),
// Algorithm 5.1 step 2; Sec. 5.2 Eqs. (5.45)-(5.48), with the typos of
// docs/interpretations.md#lqg-and-drill-string-misprints corrected: the standard steady-state filter).
//
// Model (sample j = instant t_j at which the sensor sample was TAKEN):
//     x(j+1) = Ad x(j) + Bd u(j) + Bzd z(j) + G w(j),     w ~ N(0, W),
//     y(j)   = C x(j)  + D u(j)  + Dz z(j) + v(j),        v ~ N(0, V),
// w, v white and mutually independent, u the known (applied) control, z the
// MEASURED disturbance (e.g. the ground acceleration of Sec. 5.2) -- both
// known inputs of the filter, not noise.
//
// Steady-state gains, from the dual DARE (linalg::solve_dare(Ad', C', GWG', V)):
//     Sigma = Ad Sigma Ad' - Ad Sigma C'(V + C Sigma C')^-1 C Sigma Ad' + G W G'
//             (the a-priori error covariance of x^(j|j-1); Eq. (5.25)/(5.47)),
//     M     = Sigma C' (V + C Sigma C')^-1   (filter gain S_K / S_LQG, Eqs. (5.24), (5.47)),
//     L     = Ad M                           (predictor gain; equals K' of the dual DARE),
//     Sigma_f = (I - M C) Sigma (I - M C)' + M V M'   (a-posteriori covariance, Joseph form).
// Recursion (filter = "current estimate" form and predictor form together):
//     correct:  x^(j|j)   = x^(j|j-1) + M (y(j) - C x^(j|j-1) - D u(j) - Dz z(j)),
//     predict:  x^(j+1|j) = Ad x^(j|j) + Bd u(j) + Bzd z(j),
// so that x^(j+1|j) = Ad (I - M C) x^(j|j-1) + Bd u(j) + Bzd z(j) + Ad M y(j) is
// Eq. (5.46) (whose y(k+1) is the sample RECEIVED at t_{k+1}, see below) and
// correct+predict is Algorithm 5.1 step 2 (B_D u(k-1) once, L -> C).
// Error dynamics: e(j+1|j) = (Ad - L C) e(j|j-1) + G w - L v, spectral radius
// rho(Ad - L C) < 1 (estimator_spectral_radius()).
//
// One-sample measurement delay (options.delay = OneSample; Sec. 5.2, tau = h:
// the sample available at t_k is y(t_{k-1})). The exact realisation is the
// augmented model xi(k) = [x(k); y(k-1)], xi(k+1) = [[Ad, 0], [C, 0]] xi(k) +
// [Bd; D] u(k) + [Bzd; Dz] z(k) + [G w(k); v(k)], measured NOISE-FREE by
// y~(k) = [0 I] xi(k). Its measurement covariance is 0 (a DARE with a
// singular "R"), but its optimal estimate is known in closed form: y~(0..k) =
// y(-1..k-1), so E[x(k) | y~(0..k)] = E[x(k) | y(..k-1)] = x^(k|k-1), the
// PREDICTION of the undelayed filter, with covariance Sigma. The filter
// therefore runs the same recursion one sample behind (the sample y~(k) is
// corrected at the instant t_{k-1} it was taken, with the inputs u(k-1),
// z(k-1) of that instant) and reports x^(k|k-1) as the current estimate; no
// augmented Riccati equation is solved. The test compares this with an
// explicit time-varying Kalman filter of the augmented model.
//
// Usage, one sampling instant (returned references stay valid until the next call):
//   no delay:   x^(k|k)   = correct(y(k), u(k), z(k));  ...  predict(u(k), z(k));
//               or update(y(k), u(k), z(k)) when u(k) is known before the
//               estimate is needed (it returns x^(k|k) and prepares x^(k+1|k));
//   delay:      update(y~(k) = y(k-1), u(k-1), z(k-1)) returns x^(k|k-1).
// A controller that needs x^(k|k) to compute u(k) (LQG, Algorithm 5.1) calls
// predict(u(k-1), z(k-1)) then correct(y(k), ., z(k)) (D = 0 is then
// required, or u(k) would depend on itself; see baseline/lqg.hpp).
//
// Covariances of the thesis: Eq. (5.29) (drill string: V = 5.5 I_9, W = 1,
// noise through G = B_zD as in Eq. (5.25)) -> drill_string_covariances();
// Eq. (5.48) (building: V = I_20, W = 1e-6 I_60, G = I) -> building_covariances().
// full_state_model() builds the Sec. 5.1 measurement y = x + v (C = I, Eq. (5.23)).
//
// Run time: correct/predict/update are matrix-vector products into buffers
// sized by the constructor; no allocation. A non-finite sample y is not used
// (correct() sets x^(j|j) = x^(j|j-1) and last_sample_used() = false); a
// non-finite known input u or z throws InvalidArgument (the filter cannot
// guess an input it is told is known).
//
// Preconditions (constructor; names "model.<field>"): Ad n x n non-empty; Bd
// n x m (m >= 0; empty = no control input); Bzd n x nz (empty = none); C
// ny x n with ny >= 1; D ny x m and Dz ny x nz (empty = 0); G n x nw (empty =
// I_n); W nw x nw symmetric PSD; V ny x ny symmetric PD; all finite;
// (Ad, C) detectable (NotWellPosedError "(Ad, C)"); (Ad, G W^{1/2})
// stabilisable (NotWellPosedError "(Ad, G W G')": every mode on or outside
// the unit circle must be driven by the process noise, the standard
// condition for a unique stabilising Sigma); options.riccati.N empty and
// options.riccati.alpha = 1 (InvalidArgument).
// @throws DimensionError, InvalidArgument, NotWellPosedError as above;
//         NumericalError when the dual DARE fails (see riccati.hpp).
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/linalg/checks.hpp"
#include "adastab/linalg/riccati.hpp"

namespace adastab {
namespace estimate {

/// Discrete model of the filter (see the header comment; empty = default).
template <typename Scalar>
struct KalmanModel {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Matrix Ad;   ///< n x n
  Matrix Bd;   ///< n x m known control input (empty: m = 0)
  Matrix Bzd;  ///< n x nz measured disturbance input (empty: nz = 0)
  Matrix C;    ///< ny x n
  Matrix D;    ///< ny x m (empty = 0)
  Matrix Dz;   ///< ny x nz (empty = 0)
  Matrix G;    ///< n x nw process-noise input (empty = I_n)
  Matrix W;    ///< nw x nw process-noise covariance (PSD)
  Matrix V;    ///< ny x ny measurement-noise covariance (PD)
};

/// Noise input and covariances of a filter design.
template <typename Scalar>
struct NoiseCovariances {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Matrix G, W, V;
};

namespace detail {
/// The implementations behind drill_string_covariances / full_state_model on
/// the Scalar type (estimate/kalman_impl.hpp; the double instantiations are
/// compiled once, in src/estimate/kalman.cpp). Same preconditions and results.
template <typename Scalar>
NoiseCovariances<Scalar> drill_string_covariances(
    const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& Bzd, Eigen::Index ny);
template <typename Scalar>
KalmanModel<Scalar> full_state_model(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& Ad,
                                     const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& Bd,
                                     const NoiseCovariances<Scalar>& noise);
}  // namespace detail

/// Sec. 5.1, Eqs. (5.23), (5.25), (5.29): the process noise enters through the
/// disturbance (friction) input, G = B_zD, W = 1 per channel; V = 5.5 I_ny.
template <typename DB>
NoiseCovariances<typename DB::Scalar> drill_string_covariances(const Eigen::MatrixBase<DB>& Bzd,
                                                               Eigen::Index ny) {
  return detail::drill_string_covariances<typename DB::Scalar>(Bzd, ny);
}

/// Sec. 5.2, Eq. (5.48): G = I_n, W = 1e-6 I_n, V = I_ny (the thesis: n = 60, ny = 20).
template <typename Scalar>
NoiseCovariances<Scalar> building_covariances(Eigen::Index n = 60, Eigen::Index ny = 20);

/// Sec. 5.1, Eq. (5.23): the full state measured with noise, y = x + v (C = I).
template <typename DA, typename DB>
KalmanModel<typename DA::Scalar> full_state_model(const Eigen::MatrixBase<DA>& Ad, const Eigen::MatrixBase<DB>& Bd,
                                                  const NoiseCovariances<typename DA::Scalar>& noise) {
  return detail::full_state_model<typename DA::Scalar>(Ad, Bd, noise);
}

/// Whether the sensor sample available at t_k is y(t_k) or y(t_{k-1}).
enum class MeasurementDelay {
  None,       ///< current estimate x^(k|k)
  OneSample,  ///< tau = h (Sec. 5.2): current estimate x^(k|k-1)
};

template <typename Scalar>
struct KalmanOptions {
  MeasurementDelay delay = MeasurementDelay::None;
  /// Options of the dual DARE (N must be empty and alpha 1).
  linalg::RiccatiOptions<Scalar> riccati;
};

/// The steady-state Kalman filter (see the header comment).
template <typename Scalar>
class SteadyStateKalman {
 public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Model = KalmanModel<Scalar>;
  using Options = KalmanOptions<Scalar>;
  using VectorRef = Eigen::Ref<const Vector>;

  explicit SteadyStateKalman(const Model& model, const Options& options = Options());

  Eigen::Index states() const noexcept { return n_; }
  Eigen::Index inputs() const noexcept { return m_; }
  Eigen::Index disturbances() const noexcept { return nz_; }
  Eigen::Index outputs() const noexcept { return ny_; }
  const Model& model() const noexcept { return model_; }
  const Options& options() const noexcept { return options_; }

  /// x0: prior mean of the state at the instant the first processed sample
  /// was taken (with the delay: one sample before the first update).
  void reset(const VectorRef& x0);
  void reset();

  /// Measurement update with the sample y(j) = C x(j) + D u(j) + Dz z(j) + v(j);
  /// returns x^(j|j). A non-finite y is not used (x^(j|j) = x^(j|j-1)).
  /// @throws DimensionError (sizes), InvalidArgument (non-finite u or z).
  const Vector& correct(const VectorRef& y, const VectorRef& u, const VectorRef& z);

  /// The measurement update of an instant without a usable sample:
  /// x^(j|j) = x^(j|j-1).
  const Vector& skip_measurement();

  /// Time update with the inputs held over [t_j, t_{j+1}); returns x^(j+1|j).
  /// @throws DimensionError (sizes), InvalidArgument (non-finite u or z).
  const Vector& predict(const VectorRef& u, const VectorRef& z);

  /// correct(y, u, z) then predict(u, z): (u, z) are the inputs of the
  /// instant the sample was taken, also held over the following interval.
  /// Returns current_estimate(): x^(j|j) without delay, x^(j+1|j) with it
  /// (then j = k - 1 and that is the estimate of the current state x(k)).
  const Vector& update(const VectorRef& y, const VectorRef& u, const VectorRef& z);

  /// Initial estimate from one sample instead of a prior: x^(j|j) =
  /// C^+ (y - D u - Dz z), the minimum-norm least-squares state (exact when C
  /// has full column rank, e.g. C = I in Sec. 5.1; docs/interpretations.md#lqg-and-drill-string-misprints: the
  /// LQG's initial estimate is "the first measurement"). C^+ is computed once
  /// by the constructor. A non-finite y leaves the estimate unchanged.
  const Vector& initialize_from_measurement(const VectorRef& y, const VectorRef& u, const VectorRef& z);

  /// x^(j|j) after the last correct() (or reset()).
  const Vector& filtered() const noexcept { return filtered_; }
  /// x^(j+1|j) after the last predict() (or the prior after reset()).
  const Vector& predicted() const noexcept { return predicted_; }
  /// The estimate of the current state: filtered() (no delay), predicted() (delay).
  const Vector& current_estimate() const noexcept {
    return options_.delay == MeasurementDelay::None ? filtered_ : predicted_;
  }
  /// y - C x^(j|j-1) - D u - Dz z of the last used sample (0 when none).
  const Vector& innovation() const noexcept { return innovation_; }
  /// Whether the last correct() used its sample.
  bool last_sample_used() const noexcept { return used_; }

  /// M = Sigma C' (V + C Sigma C')^-1 (n x ny), S_K of Eq. (5.47).
  const Matrix& filter_gain() const noexcept { return M_; }
  /// L = Ad M (n x ny).
  const Matrix& predictor_gain() const noexcept { return L_; }
  /// Sigma: a-priori error covariance (of predicted()).
  const Matrix& prior_covariance() const noexcept { return riccati_.P; }
  /// Sigma_f: a-posteriori error covariance (of filtered()).
  const Matrix& posterior_covariance() const noexcept { return Sigma_f_; }
  /// Error covariance of current_estimate().
  const Matrix& current_covariance() const noexcept {
    return options_.delay == MeasurementDelay::None ? Sigma_f_ : riccati_.P;
  }
  /// rho(Ad - L C) (= rho((I - M C) Ad)): decay of the estimation error.
  Scalar estimator_spectral_radius() const noexcept { return rho_; }
  /// The dual DARE's result (P = Sigma, K = L', eigenvalues of Ad' - C' L').
  const linalg::RiccatiResult<Scalar>& riccati() const noexcept { return riccati_; }

 private:
  static Model normalised(const Model& in);
  void design();
  void check_inputs(const VectorRef& u, const VectorRef& z) const;

  Model model_;
  Options options_;
  Eigen::Index n_ = 0, m_ = 0, nz_ = 0, ny_ = 0;
  bool has_D_ = false, has_Dz_ = false;
  linalg::RiccatiResult<Scalar> riccati_;
  Matrix M_, L_, Sigma_f_, C_pinv_;
  Scalar rho_ = Scalar(0);
  Vector filtered_, predicted_, innovation_;
  bool used_ = false;
};

}  // namespace estimate
}  // namespace adastab

#include "adastab/estimate/kalman_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace estimate {
extern template class SteadyStateKalman<double>;
extern template NoiseCovariances<double> building_covariances<double>(Eigen::Index, Eigen::Index);
namespace detail {
extern template NoiseCovariances<double> drill_string_covariances<double>(const Eigen::Ref<const Eigen::MatrixXd>&,
                                                                          Eigen::Index);
extern template KalmanModel<double> full_state_model<double>(const Eigen::Ref<const Eigen::MatrixXd>&,
                                                             const Eigen::Ref<const Eigen::MatrixXd>&,
                                                             const NoiseCovariances<double>&);
}  // namespace detail
}  // namespace estimate
}  // namespace adastab
