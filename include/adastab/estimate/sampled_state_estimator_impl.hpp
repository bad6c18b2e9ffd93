#pragma once
// adastab/estimate/sampled_state_estimator_impl.hpp -- the member bodies of
// SampledStateEstimator (Algorithm 5.1 step 2, Eq. (5.46); see sampled_state_estimator.hpp).

#include <Eigen/Dense>
#include <algorithm>
#include <exception>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/estimate/sampled_state_estimator.hpp"

namespace adastab {
namespace estimate {

template <typename Scalar>
SampledStateEstimator<Scalar>::SampledStateEstimator(const Model& model, const Options& options)
    : filter_(model, options.kalman), initial_(options.initial_estimate) {
  const Eigen::Index n = filter_.states();
  delayed_ = options.kalman.delay == MeasurementDelay::OneSample;
  const Matrix& D = filter_.model().D;
  if (!delayed_ && D.size() != 0 && D.cwiseAbs().maxCoeff() > Scalar(0))
    throw InvalidArgument("model.D",
                          "must be zero without a measurement delay (u(k) computed from x^(k|k) would depend "
                          "on itself through y(k) = C x + D u(k)); use KalmanOptions::delay = OneSample");
  if (options.x0.size() != 0) {
    require_size("options.x0", options.x0, n, 1);
    require_finite("options.x0", options.x0);
  }
  x0_ = options.x0.size() != 0 ? options.x0 : Vector::Zero(n);
  zero_u_ = Vector::Zero(filter_.inputs());
  zero_z_ = Vector::Zero(filter_.disturbances());
  z_prev_ = zero_z_;
  reset();
}

template <typename Scalar>
auto SampledStateEstimator<Scalar>::step(long long k, const VectorRef& y, const VectorRef& u_applied_prev,
                                         const VectorRef& z) -> const Vector& {
  try {
    if (!started_) {
      const bool first = initial_ == InitialEstimate::FirstMeasurement;
      if (delayed_) {
        // The sample is y(k-1), taken at rest: u(k-1) = 0, z(k-1) = 0.
        if (first) filter_.initialize_from_measurement(y, zero_u_, zero_z_);
        else filter_.correct(y, zero_u_, zero_z_);
        filter_.predict(zero_u_, zero_z_);
      } else {
        if (first) filter_.initialize_from_measurement(y, zero_u_, z);  // D = 0
        else filter_.correct(y, zero_u_, z);
      }
      started_ = true;
    } else {
      const long long gap = std::max<long long>(1, k - last_k_);
      if (delayed_) {
        // Missed instants: no sample, control held, last z.
        for (long long i = 1; i < gap; ++i) {
          filter_.skip_measurement();
          filter_.predict(u_applied_prev, z_prev_);
        }
        // Eq. (5.46): y(k-1) corrected with the inputs of t_{k-1}, then propagated.
        filter_.correct(y, u_applied_prev, z_prev_);
        filter_.predict(u_applied_prev, z_prev_);
      } else {
        // Algorithm 5.1 step 2: B_D u(k-1) once per interval, then y(k).
        for (long long i = 0; i < gap; ++i) {
          if (i > 0) filter_.skip_measurement();
          filter_.predict(u_applied_prev, z_prev_);
        }
        filter_.correct(y, zero_u_, z);  // D = 0: u(k) does not enter y(k)
      }
    }
  } catch (const std::exception&) {
    reset();
    throw;
  }
  z_prev_ = z;
  last_k_ = k;
  return filter_.current_estimate();
}

template <typename Scalar>
void SampledStateEstimator<Scalar>::reset() {
  filter_.reset(x0_);
  z_prev_.setZero();
  started_ = false;
  last_k_ = -1;
}

}  // namespace estimate
}  // namespace adastab
