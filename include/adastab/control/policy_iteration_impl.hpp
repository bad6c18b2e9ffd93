#pragma once
// Bodies of PolicyIteration (Alg. 4.1); double: src/control/policy_iteration.cpp.

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "adastab/control/policy_iteration.hpp"

namespace adastab {

template <typename Scalar>
const char* PolicyIteration<Scalar>::name() const noexcept { return "PolicyIteration"; }

template <typename Scalar>
void PolicyIteration<Scalar>::compute_control(const Input& in, Eigen::Ref<Vector> u) {
  auto& d = this->mutable_diagnostics();
  const Scalar t = in.time;
  const auto& x = in.state;
  // An update skipped by the interface (non-finite input) or a saturated
  // previous control breaks the integral identity (4.30): start afresh.
  const bool gap = have_prev_ && d.updates != last_seen_update_ + 1;
  const bool saturated = have_prev_ && !(this->last_control() - u_prev_).isZero(Scalar(0));
  const Scalar dt = have_prev_ ? t - t_prev_ : Scalar(0);
  const Scalar c_meas = in.running_cost;
  const bool bad_cost = std::isinf(static_cast<double>(c_meas));
  if (!have_prev_) {
    start_interval(t, x);
  } else if (gap || saturated || !(dt > Scalar(0)) || bad_cost) {
    discard_interval(t, x);
    if (bad_cost) this->set_fallback(FallbackReason::NonFiniteInput);
  } else {
    // Running cost over [t_prev, t] under the policy active since t_prev.
    Scalar c;
    if (std::isnan(static_cast<double>(c_meas))) {
      wx_.noalias() = W_ * x_prev_;
      c = x_prev_.dot(wx_);
      wx_.noalias() = W_ * x;
      c = Scalar(0.5) * dt * (c + x.dot(wx_));
    } else {
      c = c_meas;
    }
    acc_ += c;
    if (t - t_meas_ >= opt_.measurement_spacing * (Scalar(1) - opt_.timing_tolerance)) {
      qv_(k_ - 1) = acc_;
      X_.col(k_) = x;
      acc_ = Scalar(0);
      t_meas_ = t;
      ++k_;
      if (k_ == N_ + 1) {
        process_interval();
        start_interval(t, x);  // the boundary measurement opens the next interval
      }
    }
  }
  last_seen_update_ = d.updates;
  have_prev_ = true;
  t_prev_ = t;
  x_prev_ = x;
  u.noalias() = -K_ * x;
  u_prev_ = u;
  d.state_gain = K_;
  d.phase = status_.learning ? "learning" : "holding";
}

template <typename Scalar>
void PolicyIteration<Scalar>::fallback_control(const Input& in, Eigen::Ref<Vector> u) {
  u.noalias() = -K0_ * in.state;
  u_prev_ = u;
}

template <typename Scalar>
void PolicyIteration<Scalar>::do_reset() {
  K_ = K0_;
  update_weight();
  have_prev_ = false;
  have_theta_ = false;
  k_ = 0;
  acc_ = Scalar(0);
  last_seen_update_ = -1;
  u_prev_.setZero();
  status_.learning = true;
  status_.last_outcome = IntervalOutcome::None;
  status_.intervals = status_.rejected_intervals = status_.discarded_intervals = 0;
  status_.policy_updates = status_.change_detections = status_.iterations_since_restart = 0;
  status_.last_condition = status_.last_relative_change = status_.last_relative_residual = 0;
  status_.value_matrix.setZero();
  auto& d = this->mutable_diagnostics();
  d.state_gain = K_;
  d.phase = "learning";
}

template <typename Scalar>
void PolicyIteration<Scalar>::init(const Eigen::Ref<const Matrix>& B, const Eigen::Ref<const Matrix>& Q,
                                   const Eigen::Ref<const Matrix>& R, const Eigen::Ref<const Matrix>& K0) {
  const Eigen::Index n = B.rows(), m = B.cols();
  if (m == 0) throw DimensionError("B", "must have at least one column");
  require_finite("B", B);
  require_size("Q", Q, n, n);
  require_finite("Q", Q);
  require_positive_definite("Q", Q);
  require_size("R", R, m, m);
  require_finite("R", R);
  require_positive_definite("R", R);
  require_size("K0", K0, m, n);
  require_finite("K0", K0);
  require_positive("options.measurement_spacing", opt_.measurement_spacing);
  const Eigen::Index p = n * (n + 1) / 2;
  if (opt_.measurements < 0)
    throw InvalidArgument("options.measurements", "must be >= 0 (0 selects n(n+1)/2)");
  const Eigen::Index N = opt_.measurements == 0 ? p : Eigen::Index(opt_.measurements);
  if (N < p)
    throw InvalidArgument("options.measurements",
                          "must be >= n(n+1)/2 = " + std::to_string(p) + " (the unknowns of P)");
  require_positive("options.eps_stop", opt_.eps_stop);
  require_positive("options.eps_start", opt_.eps_start);
  if (!(opt_.eps_start > opt_.eps_stop))
    throw InvalidArgument("options.eps_start", "must be > options.eps_stop");
  if (!(std::isfinite(double(opt_.max_condition)) && opt_.max_condition > Scalar(1)))
    throw InvalidArgument("options.max_condition", "must be finite and > 1");
  if (!(std::isfinite(double(opt_.state_noise_floor)) && opt_.state_noise_floor >= Scalar(0)))
    throw InvalidArgument("options.state_noise_floor", "must be finite and >= 0");
  if (!(opt_.timing_tolerance >= Scalar(0) && opt_.timing_tolerance < Scalar(1)))
    throw InvalidArgument("options.timing_tolerance", "must be in [0, 1)");

  n_ = n;
  p_ = p;
  N_ = N;
  Q_ = (Q + Q.transpose()) / Scalar(2);
  R_ = (R + R.transpose()) / Scalar(2);
  K0_ = K0;
  Eigen::LLT<Matrix> lr(R_);
  RinvBt_ = lr.solve(B.transpose());  // m x n, the policy update K = R^-1 B' P
  K_ = K0_;
  W_.resize(n, n);
  RK_.resize(m, n);
  X_.resize(n, N + 1);
  qv_.resize(N);
  G_.resize(N, p);
  rhs_.resize(N);
  scale_.resize(p);
  y_.resize(N);
  theta_.resize(p);
  Rinv_.resize(p, p);
  qr_ = Eigen::ColPivHouseholderQR<Matrix>(N, p);
  P_.resize(n, n);
  Pprev_.resize(n, n);
  Pref_.resize(n, n);
  Knew_.resize(m, n);
  // Storage for the per-update factorisation, sized by factorising I: Eigen's
  // LLT(size) constructor leaves its ComputationInfo uninitialised, and
  // assigning such an object reads it (undefined behaviour, reported by
  // UndefinedBehaviorSanitizer in the dev preset).
  llt_.compute(Matrix::Identity(n, n));
  x_prev_.resize(n);
  wx_.resize(n);
  u_prev_.resize(m);
  status_.value_matrix = Matrix::Zero(n, n);
  do_reset();
}

template <typename Scalar>
void PolicyIteration<Scalar>::update_weight() {
  // W = Q + K' R K: the running-cost weight of the policy u = -K x.
  RK_.noalias() = R_ * K_;
  W_ = Q_;
  W_.noalias() += K_.transpose() * RK_;
}

template <typename Scalar>
void PolicyIteration<Scalar>::start_interval(Scalar t, const Eigen::Ref<const Vector>& x) {
  X_.col(0) = x;
  k_ = 1;
  acc_ = Scalar(0);
  t_meas_ = t;
}

template <typename Scalar>
void PolicyIteration<Scalar>::discard_interval(Scalar t, const Eigen::Ref<const Vector>& x) {
  if (k_ > 1) {
    ++status_.discarded_intervals;
    status_.last_outcome = IntervalOutcome::Discarded;
  }
  start_interval(t, x);
}

template <typename Scalar>
void PolicyIteration<Scalar>::set_policy(const Matrix& K) {
  K_ = K;
  update_weight();
}

template <typename Scalar>
void PolicyIteration<Scalar>::restart_learning(bool from_initial) {
  status_.learning = true;
  status_.iterations_since_restart = 0;
  have_theta_ = false;
  if (from_initial) set_policy(K0_);
}

template <typename Scalar>
void PolicyIteration<Scalar>::process_interval() {
  ++status_.intervals;
  // Homogeneous scaling: gamma(x/s) theta = q/s^2 has the same theta and
  // keeps the squares away from under/overflow.
  Scalar s = Scalar(0);
  for (Eigen::Index k = 0; k <= N_; ++k) s = std::max(s, X_.col(k).norm());
  if (!(s > opt_.state_noise_floor) || !(s > Scalar(0)) || !std::isfinite(double(s))) {
    reject(IntervalOutcome::StateBelowNoiseFloor);
    return;
  }
  const Scalar is = Scalar(1) / s;
  for (Eigen::Index j = 0; j < N_; ++j) {
    Eigen::Index c = 0;
    for (Eigen::Index b = 0; b < n_; ++b) {
      const Scalar x0b = X_(b, j) * is, x1b = X_(b, j + 1) * is;
      for (Eigen::Index a = 0; a <= b; ++a, ++c)
        G_(j, c) = X_(a, j) * is * x0b - X_(a, j + 1) * is * x1b;
    }
    rhs_(j) = qv_(j) * is * is;
  }
  // Column equilibration (van der Sluis: within sqrt(p) of the best
  // diagonal scaling), so that the condition number measures information,
  // not units.
  for (Eigen::Index c = 0; c < p_; ++c) {
    const Scalar cn = G_.col(c).norm();
    if (!(cn > Scalar(0)) || !std::isfinite(double(cn))) {
      status_.last_condition = std::numeric_limits<Scalar>::infinity();
      reject(IntervalOutcome::IllConditioned);
      return;
    }
    scale_(c) = Scalar(1) / cn;
    G_.col(c) *= scale_(c);
  }
  if (!rhs_.allFinite()) {  // overflowing cost integrals: nothing usable
    ++status_.discarded_intervals;
    fail(IntervalOutcome::Discarded, FallbackReason::NonFiniteInput);
    return;
  }
  qr_.compute(G_);
  // cond_1(R) = ||R||_1 ||R^-1||_1 by explicit back substitution on p x p.
  const auto& QR = qr_.matrixQR();
  Scalar rnorm = Scalar(0);
  for (Eigen::Index c = 0; c < p_; ++c) {
    Scalar cs = Scalar(0);
    for (Eigen::Index r = 0; r <= c; ++r) cs += std::abs(QR(r, c));
    rnorm = std::max(rnorm, cs);
  }
  bool singular = false;
  for (Eigen::Index c = 0; c < p_ && !singular; ++c) singular = !(std::abs(QR(c, c)) > Scalar(0));
  Scalar cond = std::numeric_limits<Scalar>::infinity();
  if (!singular) {
    Rinv_.setZero();
    for (Eigen::Index c = 0; c < p_; ++c) {
      Rinv_(c, c) = Scalar(1) / QR(c, c);
      for (Eigen::Index r = c - 1; r >= 0; --r) {
        Scalar acc = Scalar(0);
        for (Eigen::Index l = r + 1; l <= c; ++l) acc += QR(r, l) * Rinv_(l, c);
        Rinv_(r, c) = -acc / QR(r, r);
      }
    }
    Scalar inorm = Scalar(0);
    for (Eigen::Index c = 0; c < p_; ++c) inorm = std::max(inorm, Rinv_.col(c).template lpNorm<1>());
    cond = rnorm * inorm;
  }
  status_.last_condition = cond;
  if (!(cond <= opt_.max_condition)) {
    reject(IntervalOutcome::IllConditioned);
    return;
  }
  // Least squares: y = Q' rhs, R z = y(0:p), theta = Pi z (unscaled).
  y_ = rhs_;
  // Q' y by the stored reflectors H_k = I - tau_k v_k v_k' (v_k(0) = 1):
  // Eigen's householderQ().adjoint() application allocates a workspace.
  {
    const auto& tau = qr_.hCoeffs();
    for (Eigen::Index k = 0; k < p_; ++k) {
      Scalar dot = y_(k);
      for (Eigen::Index r = k + 1; r < N_; ++r) dot += QR(r, k) * y_(r);
      const Scalar f = tau(k) * dot;
      y_(k) -= f;
      for (Eigen::Index r = k + 1; r < N_; ++r) y_(r) -= f * QR(r, k);
    }
  }
  const Scalar rn = rhs_.norm();
  status_.last_relative_residual = (N_ > p_ && rn > Scalar(0)) ? y_.tail(N_ - p_).norm() / rn : Scalar(0);
  for (Eigen::Index r = p_ - 1; r >= 0; --r) {
    Scalar acc = y_(r);
    for (Eigen::Index l = r + 1; l < p_; ++l) acc -= QR(r, l) * y_(l);
    y_(r) = acc / QR(r, r);
  }
  const auto& perm = qr_.colsPermutation().indices();
  for (Eigen::Index c = 0; c < p_; ++c) theta_(perm(c)) = y_(c) * scale_(perm(c));
  // theta -> P (off-diagonal entries were doubled in theta).
  {
    Eigen::Index c = 0;
    for (Eigen::Index b = 0; b < n_; ++b)
      for (Eigen::Index a = 0; a <= b; ++a, ++c) {
        const Scalar v = (a == b) ? theta_(c) : Scalar(0.5) * theta_(c);
        P_(a, b) = v;
        P_(b, a) = v;
      }
  }
  if (!P_.allFinite()) {
    fail(IntervalOutcome::NonFiniteResult, FallbackReason::SolverFailed);
    return;
  }
  llt_.compute(P_);
  if (llt_.info() != Eigen::Success) {
    // Informative data, but V is not a positive definite quadratic form:
    // the active policy is not admissible for the current plant.
    fail(IntervalOutcome::NotPositiveDefinite, FallbackReason::AssumptionViolated);
    if (!status_.learning) ++status_.change_detections;
    restart_learning(true);
    return;
  }
  status_.value_matrix = P_;
  const Scalar pn = P_.norm();
  if (!status_.learning) {
    // Holding: the change test applies only while the converged policy is
    // held (Sec. 4.2). Applied during learning, as Algorithm 4.1 reads
    // literally, successive value functions differ by more than eps_start
    // and every interval would restart from K0, so nothing would be learned.
    status_.last_relative_change = (P_ - Pref_).norm() / Pref_.norm();
    if (status_.last_relative_change >= opt_.eps_start) {
      ++status_.change_detections;
      status_.last_outcome = IntervalOutcome::ChangeDetected;
      const bool from_initial = opt_.restart == PolicyRestart::InitialPolicy;
      restart_learning(from_initial);
      if (!from_initial) {
        // P_ is the value function of the held policy on the new plant:
        // it is the first evaluation of the restarted iteration.
        Pprev_ = P_;
        have_theta_ = true;
        ++status_.iterations_since_restart;
        improve();
      }
    } else {
      status_.last_outcome = IntervalOutcome::Held;
    }
    return;
  }
  // Learning: convergence test only.
  ++status_.iterations_since_restart;
  if (have_theta_) {
    status_.last_relative_change = (P_ - Pprev_).norm() / pn;
    if (status_.last_relative_change <= opt_.eps_stop) {
      status_.learning = false;
      status_.last_outcome = IntervalOutcome::Converged;
      Pref_ = P_;
      if (opt_.final_improvement) improve();
      return;
    }
  }
  Pprev_ = P_;
  have_theta_ = true;
  status_.last_outcome = IntervalOutcome::Improved;
  improve();
}

template <typename Scalar>
void PolicyIteration<Scalar>::improve() {
  Knew_.noalias() = RinvBt_ * P_;
  if (!Knew_.allFinite()) {
    fail(IntervalOutcome::NonFiniteResult, FallbackReason::SolverFailed);
    return;
  }
  set_policy(Knew_);
  ++status_.policy_updates;
}

template <typename Scalar>
void PolicyIteration<Scalar>::reject(IntervalOutcome o) {
  ++status_.rejected_intervals;
  status_.last_outcome = o;
  this->set_fallback(FallbackReason::ExcitationTooLow);
}

template <typename Scalar>
void PolicyIteration<Scalar>::fail(IntervalOutcome o, FallbackReason r) {
  status_.last_outcome = o;
  this->set_fallback(r);
}

}  // namespace adastab
