// adastab/baseline/lqg.hpp -- the LQG regulator = steady-state Kalman filter
// + LQR gain (thesis Algorithm 5.1, Eqs. (5.23)-(5.25) for the drill string of
// Sec. 5.1; Eqs. (5.46)-(5.48), (5.51), (5.54)-(5.55) for the building of
// Sec. 5.2), an OUTPUT-FEEDBACK AdaptiveController.
//
// Per sampling instant t_k (Algorithm 5.1 with docs/interpretations.md#lqg-and-drill-string-misprints: B_D
// u(k-1) once, L -> C, the standard steady-state filter of estimate/kalman.hpp;
// the stepping below is estimate::SampledStateEstimator, shared with
// control::EstimatedStateFeedback):
//  no delay:  x^(k|k-1) = Ad x^(k-1|k-1) + Bd u(k-1) + Bzd z(k-1)
//             x^(k|k)   = x^(k|k-1) + M (y(k) - C x^(k|k-1) - Dz z(k))
//             u(k)      = -K x^(k|k)                          (Eq. (5.54))
//  one-sample measurement delay (Sec. 5.2, tau = h; the sample at t_k is
//  y(k-1)): x^(k-1|k-1) = x^(k-1|k-2) + M (y(k-1) - C x^(k-1|k-2) - D u(k-1)
//             - Dz z(k-1)),  x^(k|k-1) = Ad x^(k-1|k-1) + Bd u(k-1) + Bzd z(k-1),
//             u(k) = -K x^(k|k-1)                             (Eq. (5.46))
// K is an LQR gain of the filter's discrete plant (Ad, Bd): by default the
// DARE gain of (Ad, Bd, Qd, Rd) -- the thesis' Eqs. (5.24)/(5.55) with Q and
// R per sample -- or any constant gain of an LqrDesign (e.g. the exactly
// sampled cost of lqr_gain(A, B, Q, R, h)). By the separation principle the
// closed loop's eigenvalues are eig(Ad - Bd K) and eig(Ad - L C) (both forms).
//
// The known input u of the filter is the control APPLIED over the last
// interval, i.e. after the base class's saturation: the base class stores the
// clipped control as last_control() before the next compute_control(), and
// that is what is fed to the time update (the estimate therefore stays
// consistent with the plant while the actuator saturates, e.g. the
// [-200, 200] V limit of Sec. 5.1). z is in.disturbance: the measured
// disturbance (the ground acceleration of Sec. 5.2), a known filter input.
//
// Inputs read: in.measurement (y, size ny = C.rows()) and in.disturbance
// (size nz + options.ignored_disturbance_channels; the first nz channels feed
// the filter, the rest are ignored so that a scenario can pass the same
// inputs to every controller). With options.measurement_source = State the
// controller reads in.state as y instead (state_size() = n, measurement_size()
// = 0; C must be n x n, e.g. the full-state measurement y = x + v of Sec. 5.1,
// Eq. (5.23), where the loop adds the sensor noise to the state).
//
// Initial estimate (not stated by the thesis; docs/interpretations.md#lqg-and-drill-string-misprints): by
// default the first sample, x^ = C^+ (y - D u - Dz z) (exact for C = I);
// options.initial_estimate = Prior uses the prior mean options.x0 (default 0)
// and corrects it with the first sample. Before the first update the known
// inputs u(-1), z(-1) are taken as zero (plant at rest).
//
// Skipped samples: when the base class skipped instants (non-finite input:
// last control held, compute_control not called), the next update first
// propagates the estimate through the missed intervals with the held control
// and the last measured z, without measurements (the sample count comes from
// diagnostics().updates, which counts every update()).
//
// Fallback (never NaN): if the estimate or the control becomes non-finite
// (overflow) or the filter throws, u = 0 is applied (NonFiniteControl /
// SolverFailed) and the estimator is restarted (reset to the prior / first
// measurement) at the next update.
// diagnostics(): state_gain = K (m x n), closed_loop_radius = max(rho(Ad - Bd K),
// rho(Ad - L C)) (the separated closed loop), phase "estimating".
//
// Run time: two or three matrix-vector products of size n x n and n x ny; no
// allocation after construction.
//
// Preconditions (constructor): those of estimate::SteadyStateKalman for the
// model ("model.*", "(Ad, C)", "(Ad, G W G')") and of lqr_gain for (Ad, Bd,
// Qd, Rd, options.lqr) ("Ad", "Bd", "Qd", "Rd", "(Ad, Bd)", "(Ad, Qd)");
// model.Bd with >= 1 column ("model.Bd"); model.D = 0 unless the delay is
// one sample ("model.D": without the delay u(k) would depend on itself
// through y(k)); options.lqr.horizon not TimeVarying ("options.lqr.horizon");
// a given design with K of size m x n ("design.K"); options.x0 empty or n
// finite ("options.x0"); ignored_disturbance_channels, parameter_size >= 0;
// measurement_source = State requires C n x n ("model.C").
// @throws DimensionError, InvalidArgument, NotWellPosedError, NumericalError.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <exception>
#include <string>

#include "adastab/baseline/lqr.hpp"
#include "adastab/control/adaptive_controller.hpp"
#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/estimate/kalman.hpp"
#include "adastab/estimate/sampled_state_estimator.hpp"

namespace adastab {
namespace baseline {

/// FirstMeasurement (x^ = C^+ (y - D u - Dz z), default) or Prior (options.x0).
using LqgInitialEstimate = estimate::InitialEstimate;

enum class LqgMeasurementSource {
  Measurement,  ///< y = in.measurement (output feedback, state_size() = 0)
  State,        ///< y = in.state (C n x n; e.g. noisy full state, Sec. 5.1)
};

template <typename Scalar>
struct LqgOptions {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  /// Filter options: measurement delay (None / OneSample), dual-DARE options.
  estimate::KalmanOptions<Scalar> kalman;
  /// Regulator options of the (Qd, Rd) constructor: N, horizon (Infinite or
  /// Receding), Riccati options. Its disturbance_size/parameter_size are not used.
  LqrOptions<Scalar> lqr;
  LqgInitialEstimate initial_estimate = LqgInitialEstimate::FirstMeasurement;
  /// Prior mean for LqgInitialEstimate::Prior (empty = 0).
  Vector x0;
  LqgMeasurementSource measurement_source = LqgMeasurementSource::Measurement;
  /// Trailing channels of in.disturbance that the filter does not use.
  Eigen::Index ignored_disturbance_channels = 0;
  /// Size of in.parameters (read and ignored).
  Eigen::Index parameter_size = 0;
};

template <typename Scalar>
class Lqg final : public AdaptiveController<Scalar> {
  using Base = AdaptiveController<Scalar>;

 public:
  using Vector = typename Base::Vector;
  using Matrix = typename Base::Matrix;
  using Input = typename Base::Input;
  using Options = LqgOptions<Scalar>;
  using Model = estimate::KalmanModel<Scalar>;
  using Filter = estimate::SteadyStateKalman<Scalar>;
  using Estimator = estimate::SampledStateEstimator<Scalar>;
  using Design = LqrDesign<Scalar>;

  /// Filter model + LQR of (model.Ad, model.Bd) with stage cost (Qd, Rd,
  /// options.lqr.N) -- Eqs. (5.24), (5.55).
  template <typename DQ, typename DR>
  Lqg(const Model& model, const Eigen::MatrixBase<DQ>& Qd, const Eigen::MatrixBase<DR>& Rd,
      const Options& options = Options())
      : Lqg(model, design_for(model, Matrix(Qd), Matrix(Rd), options), options) {}

  /// Filter model + a constant gain designed elsewhere (design.K, m x n).
  Lqg(const Model& model, Design design, const Options& options = Options());

  const char* name() const noexcept override;
  const Filter& filter() const noexcept { return estimator_.filter(); }
  const Estimator& estimator() const noexcept { return estimator_; }
  const Design& design() const noexcept { return design_; }
  const Options& options() const noexcept { return opt_; }
  /// u = -K x^.
  const Matrix& gain() const noexcept { return design_.K; }
  /// The estimate of the current state used by the last update.
  const Vector& estimate() const noexcept { return estimator_.estimate(); }
  /// max(rho(Ad - Bd K), rho(Ad - L C)).
  Scalar closed_loop_spectral_radius() const noexcept { return rho_; }

 protected:
  void compute_control(const Input& in, Eigen::Ref<Vector> u) override;

  /// Only reached when the estimate overflowed: apply u = 0 and start the
  /// filter afresh at the next update.
  void fallback_control(const Input&, Eigen::Ref<Vector> u) override;

  void do_reset() override;

 private:
  static Design design_for(const Model& model, const Matrix& Qd, const Matrix& Rd, const Options& o);
  static typename Estimator::Options estimator_options(const Options& o);
  static Eigen::Index checked_channels(const Model& model, const Options& o);

  void init();

  Estimator estimator_;
  Design design_;
  Options opt_;
  Eigen::Index nz_ = 0;
  Scalar rho_ = Scalar(0);
};

}  // namespace baseline
}  // namespace adastab

#include "adastab/baseline/lqg_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace baseline {
extern template class Lqg<double>;
}  // namespace baseline
}  // namespace adastab
