// adastab/estimate/sampled_state_estimator.hpp -- the per-sample stepping of a
// steady-state Kalman filter inside a sampled control loop: what an
// output-feedback controller (baseline::Lqg, control::EstimatedStateFeedback)
// does at each instant t_k to obtain the estimate of the CURRENT state x(k)
// it feeds back (thesis Algorithm 5.1 step 2; Sec. 5.2 Eqs. (5.46)-(5.48);
// docs/interpretations.md#lqg-and-drill-string-misprints: B_D u(k-1) once, L -> C, i.e. the standard
// steady-state filter of estimate/kalman.hpp).
//
// step(k, y, u_prev, z) at sampling instant t_k, with u_prev = u(k-1) the
// control APPLIED over [t_{k-1}, t_k) (after saturation: the estimate stays
// consistent with the plant while the actuator saturates) and z = z(k) the
// measured disturbance (a known filter input, e.g. the ground acceleration of
// Sec. 5.2):
//  no delay:  x^(k|k-1) = Ad x^(k-1|k-1) + Bd u(k-1) + Bzd z(k-1)
//             x^(k|k)   = x^(k|k-1) + M (y(k) - C x^(k|k-1) - Dz z(k))
//             returns x^(k|k)                        (Algorithm 5.1, Eq. (5.54))
//             D must be 0 here: the control u(k) computed from x^(k|k) would
//             otherwise enter its own measurement y(k).
//  one-sample measurement delay (KalmanOptions::delay = OneSample, Sec. 5.2,
//  tau = h: the sample available at t_k is y(k-1)):
//             x^(k-1|k-1) = x^(k-1|k-2) + M (y(k-1) - C x^(k-1|k-2) - D u(k-1) - Dz z(k-1))
//             x^(k|k-1)   = Ad x^(k-1|k-1) + Bd u(k-1) + Bzd z(k-1)
//             returns x^(k|k-1)                      (Eq. (5.46))
// with the steady-state gains M, L = Ad M of Eqs. (5.47)-(5.48) (see
// kalman.hpp; the estimation error decays like rho(Ad - L C)^k).
//
// First sample (the initial estimate is not stated by the thesis;
// docs/interpretations.md#lqg-and-drill-string-misprints): InitialEstimate::FirstMeasurement (default) takes
// x^ = C^+ (y - D u - Dz z) from the first sample (exact for C = I);
// InitialEstimate::Prior starts from the prior mean options.x0 (default 0)
// and corrects it with the first sample. The known inputs before the first
// step (u(-1), and with the delay z(-1)) are taken as zero: plant at rest.
//
// Skipped samples: k is the sample index (e.g. the controller's update
// count, which also counts instants it skipped for a non-finite input).
// When k jumps by g > 1 since the last step, the g - 1 missed instants are
// propagated without measurements with the control held over them (u_prev)
// and the last z seen.
//
// Failure: if the filter throws (a non-finite known input u_prev or z, a
// size error), step() restarts the estimator (reset(): the next step is a
// first sample again) and rethrows. A non-finite y is not used by the filter
// (kalman.hpp). Callers check the returned estimate for overflow.
//
// Run time: two or three matrix-vector products (n x n, n x ny) per step
// (one more per skipped instant); no allocation after construction.
//
// Preconditions (constructor): those of SteadyStateKalman ("model.*",
// "options.riccati.*", "(Ad, C)", "(Ad, G W G')"); model.D = 0 unless the
// delay is one sample (InvalidArgument "model.D"); options.x0 empty or n
// finite ("options.x0").
// @throws DimensionError, InvalidArgument, NotWellPosedError, NumericalError.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <exception>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/estimate/kalman.hpp"

namespace adastab {
namespace estimate {

/// How the first sample initialises the estimate (docs/interpretations.md#lqg-and-drill-string-misprints).
enum class InitialEstimate {
  FirstMeasurement,  ///< x^ = C^+ (y - D u - Dz z) from the first sample (default)
  Prior,             ///< prior mean options.x0, corrected by the first sample
};

template <typename Scalar>
struct SampledStateEstimatorOptions {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  /// Measurement delay (None / OneSample) and the dual-DARE options.
  KalmanOptions<Scalar> kalman;
  InitialEstimate initial_estimate = InitialEstimate::FirstMeasurement;
  /// Prior mean for InitialEstimate::Prior (empty = 0).
  Vector x0;
};

template <typename Scalar>
class SampledStateEstimator {
 public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using VectorRef = Eigen::Ref<const Vector>;
  using Model = KalmanModel<Scalar>;
  using Filter = SteadyStateKalman<Scalar>;
  using Options = SampledStateEstimatorOptions<Scalar>;

  explicit SampledStateEstimator(const Model& model, const Options& options = Options());

  /// One sampling instant (see the header comment): y the sample available
  /// at t_k (y(k), or y(k-1) with the delay; size ny), u_applied_prev the
  /// control applied over [t_{k-1}, t_k) (size m), z the measured disturbance
  /// z(k) (size nz). Returns the estimate of x(k); valid until the next call.
  /// @throws what SteadyStateKalman::correct/predict throw (after reset()).
  const Vector& step(long long k, const VectorRef& y, const VectorRef& u_applied_prev, const VectorRef& z);

  /// Back to the state after construction: the next step() is a first sample
  /// (estimate = options.x0 until then).
  void reset();

  /// Whether a first sample has been processed since construction/reset().
  bool started() const noexcept { return started_; }
  /// Whether the sample at t_k is y(k-1) (KalmanOptions::delay = OneSample).
  bool delayed() const noexcept { return delayed_; }
  const Filter& filter() const noexcept { return filter_; }
  /// The estimate of the current state returned by the last step().
  const Vector& estimate() const noexcept { return filter_.current_estimate(); }
  /// rho(Ad - L C): decay rate of the estimation error.
  Scalar spectral_radius() const noexcept { return filter_.estimator_spectral_radius(); }
  Eigen::Index states() const noexcept { return filter_.states(); }
  Eigen::Index inputs() const noexcept { return filter_.inputs(); }
  Eigen::Index disturbances() const noexcept { return filter_.disturbances(); }
  Eigen::Index outputs() const noexcept { return filter_.outputs(); }

 private:
  Filter filter_;
  InitialEstimate initial_;
  bool delayed_ = false, started_ = false;
  long long last_k_ = -1;
  Vector x0_, zero_u_, zero_z_, z_prev_;
};

}  // namespace estimate
}  // namespace adastab

#include "adastab/estimate/sampled_state_estimator_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace estimate {
extern template class SampledStateEstimator<double>;
}  // namespace estimate
}  // namespace adastab
