#pragma once
// Bodies of EstimatedStateFeedback; double: src/control/estimated_state_feedback.cpp.

#include <algorithm>
#include <exception>
#include <memory>
#include <string>
#include <utility>

#include "adastab/control/estimated_state_feedback.hpp"

namespace adastab {
namespace control {

template <typename Scalar>
EstimatedStateFeedback<Scalar>::EstimatedStateFeedback(std::unique_ptr<Inner> inner, const Model& model,
                                                       const Options& options)
    : Base(0, checked(inner).input_size(), std::max(model.Bzd.cols(), checked(inner).disturbance_size()),
           checked(inner).parameter_size()),
      estimator_(model, estimator_options(options)),
      inner_(std::move(inner)),
      opt_(options) {
  const Eigen::Index n = estimator_.states(), m = estimator_.inputs();
  if (inner_->state_size() != n)
    throw DimensionError("inner", std::string("state_size() must equal the filter's n = model.Ad.rows() = ") +
                                      std::to_string(n) + " (is " + std::to_string(inner_->state_size()) + ")");
  if (inner_->input_size() != m)
    throw DimensionError("inner", std::string("input_size() must equal model.Bd.cols() = ") + std::to_string(m) +
                                      " (is " + std::to_string(inner_->input_size()) + ")");
  if (inner_->measurement_size() != 0)
    throw DimensionError("inner", "must be a state-feedback controller (measurement_size() = 0, is " +
                                      std::to_string(inner_->measurement_size()) + ")");
  this->set_measurement_size(estimator_.outputs());
  nz_ = estimator_.disturbances();
  nd_inner_ = inner_->disturbance_size();
  // Size the copied diagnostics once (update() then copies without allocating).
  const auto& di = inner_->diagnostics();
  auto& d = this->mutable_diagnostics();
  d.ar_coefficients = di.ar_coefficients;
  d.channel_orders = di.channel_orders;
  d.state_gain = di.state_gain;
  d.disturbance_gain = di.disturbance_gain;
  copy_inner_diagnostics();
}

template <typename Scalar>
const char* EstimatedStateFeedback<Scalar>::name() const noexcept { return "EstimatedStateFeedback"; }

template <typename Scalar>
void EstimatedStateFeedback<Scalar>::compute_control(const Input& in, Eigen::Ref<Vector> u) {
  const long long k = this->diagnostics().updates;
  try {
    // Known filter inputs: the control applied over the last interval, z(k).
    estimator_.step(k, in.measurement, this->last_control(), in.disturbance.head(nz_));
  } catch (const std::exception&) {
    this->set_fallback(FallbackReason::SolverFailed);
    u.setZero();
    return;  // the estimator has restarted itself
  }
  const Vector& xhat = estimator_.estimate();
  if (!xhat.allFinite()) {
    this->set_fallback(FallbackReason::NonFiniteControl);
    u.setZero();
    estimator_.reset();
    return;
  }
  const Input inner_in(in.time, xhat, in.disturbance.head(nd_inner_), in.parameters, in.running_cost);
  u = inner_->update(inner_in);
  copy_inner_diagnostics();
}

template <typename Scalar>
void EstimatedStateFeedback<Scalar>::fallback_control(const Input&, Eigen::Ref<Vector> u) { u.setZero(); }

template <typename Scalar>
void EstimatedStateFeedback<Scalar>::do_reset() {
  estimator_.reset();
  inner_->reset();
  copy_inner_diagnostics();
}

template <typename Scalar>
auto EstimatedStateFeedback<Scalar>::checked(const std::unique_ptr<Inner>& p) -> const Inner& {
  if (!p) throw InvalidArgument("inner", "must not be null");
  return *p;
}

template <typename Scalar>
auto EstimatedStateFeedback<Scalar>::estimator_options(const Options& o) -> typename Estimator::Options {
  typename Estimator::Options e;
  e.kalman = o.kalman;
  e.initial_estimate = o.initial_estimate;
  e.x0 = o.x0;
  return e;
}

template <typename Scalar>
void EstimatedStateFeedback<Scalar>::copy_inner_diagnostics() {
  const auto& di = inner_->diagnostics();
  auto& d = this->mutable_diagnostics();
  d.ar_order = di.ar_order;
  d.ar_coefficients = di.ar_coefficients;
  d.channel_orders = di.channel_orders;
  d.disturbance_model_radius = di.disturbance_model_radius;
  d.closed_loop_radius = di.closed_loop_radius;
  d.disturbance_model_modulus = di.disturbance_model_modulus;
  d.alpha = di.alpha;
  d.state_gain = di.state_gain;
  d.disturbance_gain = di.disturbance_gain;
  d.phase = di.phase;
  if (di.saturated) d.saturated = true;
  if (di.fallback_active) this->set_fallback(di.fallback_reason);
}

}  // namespace control
}  // namespace adastab
