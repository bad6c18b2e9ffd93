// adastab/control/policy_iteration.hpp -- the active policy-iteration
// controller of thesis Chapter 4 (Algorithm 4.1, Eqs. (4.29)-(4.39), (5.103)):
// it learns the infinite-horizon LQR law of a plant x' = A x + B u whose A is
// UNKNOWN (and may jump, e.g. a stiffness loss), from state measurements and
// running-cost integrals only. A is never given to the controller.
//
//   !!! SIGN CONVENTION !!!
//   The thesis writes u = K x with K_{i+1} = -R^-1 B' P_i (Eq. (4.17)) and
//   K0 = [0 0 0 -4] in Eq. (5.104). This library uses u = -K x everywhere:
//   the constructor takes K0 IN THE LIBRARY CONVENTION (u = -K0 x), the
//   policy update is K_{i+1} = R^-1 B' P_i, and diagnostics().state_gain is
//   K in u = -K x. To pass a gain written in the thesis' convention use
//   PolicyIteration::from_thesis_gain(K0_thesis) (= -K0_thesis), e.g. the
//   thesis' damping law (5.104) becomes K0 = [0 0 0 4].
//
// Algorithm (see docs/controllers_policy_iteration.md for every deviation)
// -----------------------------------------------------------------------
// The controller is updated at sampling instants (any rate; typically exactly
// the measurement spacing dt). A *measurement* is taken at the first instant
// of an interval and then whenever at least `measurement_spacing` seconds
// have passed since the previous measurement (thesis-notes item 8: states
// x(t_i + k dt), k = 0..N, N = 10 for the thesis' n = 4, dt = 0.165 s).
// Between two measurements the running cost
//     q_j = int x'Q x + u'R u dt = int x'(Q + K_i' R K_i) x dt     (Eq. (4.31))
// is accumulated from ControllerInput::running_cost (the measured integral
// over [t_prev, t]) or, when that is NaN, by the trapezoidal rule on the
// controller's own samples with the active policy (error O(delta^2) per
// caller step delta, see the docs).
// After N + 1 measurements (one adaptation interval, h = N dt; consecutive
// intervals share their boundary measurement) the value function
// V(x) = x' P_i x of the active policy is identified from Eq. (4.38),
//     (gamma(x(t_i + d_j)) - gamma(x(t_i + d_j + dt))) theta_i = q_j,  j = 1..N,
// gamma(x) = [x1^2, x1 x2, x2^2, x1 x3, ..., xn^2] (Eq. (4.35)) and
// theta = [p11, 2 p12, p22, 2 p13, ...] (the off-diagonal entries doubled, so
// that gamma(x) theta = x' P x exactly; Eq. (4.33) omits the 2). The system
// is solved by column-pivoted Householder QR of the column-equilibrated
// regression matrix (least squares, Eq. (5.103), when N > n(n+1)/2; never
// the normal equations or an explicit inverse). Then:
//   * learning: if ||P_i - P_{i-1}||_F <= eps_stop ||P_i||_F the iteration
//     has converged and the policy is held (by default after one final
//     improvement step K = R^-1 B' P_i); otherwise K_{i+1} = R^-1 B' P_i;
//   * holding (thesis-notes item 9): only the change test
//     ||P_i - P_ref||_F >= eps_start ||P_ref||_F is made (P_ref: the value
//     function at convergence); a change restarts learning from K0 (the
//     thesis, Sec. 4.2 and Alg. 4.1 line 10) or, as an option, from the held
//     policy.
// Excitation guard (thesis-notes item 10): an interval whose equilibrated
// regression matrix has cond_1(R) > max_condition, or whose largest sampled
// state norm is <= state_noise_floor, is not used (neither for learning nor
// for change detection); the update reports FallbackReason::ExcitationTooLow.
//
// Safety: an identified P that is not finite, or a gain that is not finite,
// leaves the policy unchanged (FallbackReason::SolverFailed). A finite P that
// is not positive definite although the interval passed the guard means the
// active policy is not admissible for the current plant (Lemma 4.1's premise
// fails): the controller returns to K0 and restarts learning
// (FallbackReason::AssumptionViolated). An interval containing a non-finite
// input, a non-increasing time, an infinite running cost or a saturated
// control is discarded. update() never allocates after construction.
//
// Preconditions (constructor; the exception names the argument)
// -------------------------------------------------------------
//  B n x m (n, m >= 1), finite. Q n x n symmetric positive definite (the
//  thesis requires Q > 0, Sec. 4.1 / Lemma 4.1), R m x m symmetric positive
//  definite, K0 m x n finite (library convention). options: measurement_spacing
//  finite > 0; measurements >= n(n+1)/2 (or 0 = n(n+1)/2); 0 < eps_stop <
//  eps_start, both finite; max_condition finite > 1; state_noise_floor finite
//  >= 0; 0 <= timing_tolerance < 1.
// @throws adastab::DimensionError   non-conforming sizes of B, Q, R, K0.
// @throws adastab::InvalidArgument  everything else above.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "adastab/control/adaptive_controller.hpp"
#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"

namespace adastab {

/// Where policy iteration restarts after a detected parameter change.
enum class PolicyRestart {
  InitialPolicy,  ///< K0 (thesis Sec. 4.2, Algorithm 4.1 line 10) -- default
  HeldPolicy,     ///< continue from the policy held when the change was detected
};

/// What happened at the end of the last adaptation interval.
enum class IntervalOutcome {
  None,                  ///< no interval completed yet
  Improved,              ///< learning: P identified, policy improved (Eq. (4.17))
  Converged,             ///< learning: convergence test passed, policy now held
  Held,                  ///< holding: no change detected
  ChangeDetected,        ///< holding: value function changed, learning restarted
  IllConditioned,        ///< guard: cond(regression) > max_condition, not used
  StateBelowNoiseFloor,  ///< guard: max ||x|| <= state_noise_floor, not used
  NotPositiveDefinite,   ///< P finite but not > 0: policy not admissible, back to K0
  NonFiniteResult,       ///< P or the new gain not finite: policy kept
  Discarded,             ///< interval broken (non-finite input, time step <= 0,
                         ///< infinite running cost, saturation): restarted
};

inline const char* to_string(IntervalOutcome o) noexcept {
  switch (o) {
    case IntervalOutcome::None: return "none";
    case IntervalOutcome::Improved: return "improved";
    case IntervalOutcome::Converged: return "converged";
    case IntervalOutcome::Held: return "held";
    case IntervalOutcome::ChangeDetected: return "change detected";
    case IntervalOutcome::IllConditioned: return "ill-conditioned";
    case IntervalOutcome::StateBelowNoiseFloor: return "state below noise floor";
    case IntervalOutcome::NotPositiveDefinite: return "not positive definite";
    case IntervalOutcome::NonFiniteResult: return "non-finite result";
    case IntervalOutcome::Discarded: return "discarded";
  }
  return "unknown";
}

template <typename Scalar>
struct PolicyIterationOptions {
  /// Minimum time dt between two measurements [s] (thesis Sec. 5.4: 0.165 s;
  /// also the time shift Delta t of Eq. (4.30)).
  Scalar measurement_spacing = Scalar(0.165);
  /// N, regression rows per interval (N + 1 measured states). 0 selects
  /// n(n+1)/2, Algorithm 4.1's count (= 10 for the thesis' n = 4). More rows
  /// give the least-squares solution of Eq. (5.103).
  int measurements = 0;
  /// Convergence test (learning): ||P_i - P_{i-1}||_F <= eps_stop ||P_i||_F.
  Scalar eps_stop = Scalar(1e-3);
  /// Change test (holding): ||P_i - P_ref||_F >= eps_start ||P_ref||_F.
  Scalar eps_start = Scalar(5e-2);
  /// Excitation guard: maximum 1-norm condition number of the R factor of the
  /// column-equilibrated regression matrix. Default 1e-4 / eps (4.5e11 for
  /// double): with exact data (relative error ~eps) the identified P is then
  /// accurate to ~1e-4 relative. With measured (noisy) data or the
  /// trapezoidal cost, lower it to ~ (accuracy wanted) / (data accuracy).
  Scalar max_condition = Scalar(1e-4) / std::numeric_limits<Scalar>::epsilon();
  /// Excitation guard: an interval whose largest sampled ||x||_2 is <= this
  /// (absolute, state units; the sensor noise level) is not used. 0: only an
  /// exactly zero state is rejected.
  Scalar state_noise_floor = Scalar(0);
  /// Restart after a detected change.
  PolicyRestart restart = PolicyRestart::InitialPolicy;
  /// On convergence hold K = R^-1 B' P_i (one more improvement, admissible and
  /// no worse by Lemmas 4.1-4.2) instead of the thesis' K_i.
  bool final_improvement = true;
  /// A measurement is due when t - t_last >= measurement_spacing (1 - tol).
  Scalar timing_tolerance = Scalar(1e-6);
};

/// Counters and the latest identification (all sized at construction).
template <typename Scalar>
struct PolicyIterationStatus {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  bool learning = true;                ///< false: holding a converged policy
  IntervalOutcome last_outcome = IntervalOutcome::None;
  long long intervals = 0;             ///< completed adaptation intervals
  long long rejected_intervals = 0;    ///< excitation guard rejections
  long long discarded_intervals = 0;   ///< broken intervals (see IntervalOutcome::Discarded)
  long long policy_updates = 0;        ///< gains computed by Eq. (4.17)
  long long change_detections = 0;
  long long iterations_since_restart = 0;  ///< accepted learning intervals since (re)start
  Scalar last_condition = 0;           ///< cond_1(R) of the last completed interval
  Scalar last_relative_change = 0;     ///< the ratio tested by the last eps test
  Scalar last_relative_residual = 0;   ///< ||Gamma theta - q|| / ||q|| (0 if N = n(n+1)/2)
  Matrix value_matrix;                 ///< last accepted P_i (n x n)
};

/// Policy iteration (thesis Algorithm 4.1). u = -K x, K0 given in that
/// convention (see the header comment).
template <typename Scalar = double>
class PolicyIteration final : public AdaptiveController<Scalar> {
  using Base = AdaptiveController<Scalar>;

 public:
  using typename Base::Input;
  using typename Base::Matrix;
  using typename Base::Vector;
  using Options = PolicyIterationOptions<Scalar>;
  using Status = PolicyIterationStatus<Scalar>;

  /// Converts a gain of the thesis' convention u = K x into this library's
  /// u = -K x (returns -K).
  template <typename D>
  static Matrix from_thesis_gain(const Eigen::MatrixBase<D>& K_thesis) {
    return -K_thesis;
  }

  /// @param B   n x m input matrix
  /// @param Q   n x n state weight, symmetric positive definite
  /// @param R   m x m input weight, symmetric positive definite
  /// @param K0  m x n initial stabilising policy, u = -K0 x (LIBRARY convention)
  template <typename DB, typename DQ, typename DR, typename DK>
  PolicyIteration(const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DQ>& Q,
                  const Eigen::MatrixBase<DR>& R, const Eigen::MatrixBase<DK>& K0,
                  const Options& options = Options())
      : Base(checked_rows(B), B.cols(), 0, 0), opt_(options) {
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
    llt_ = Eigen::LLT<Matrix>(n);
    x_prev_.resize(n);
    wx_.resize(n);
    u_prev_.resize(m);
    status_.value_matrix = Matrix::Zero(n, n);
    do_reset();
  }

  const char* name() const noexcept override { return "PolicyIteration"; }

  /// The active gain K (u = -K x, library convention).
  const Matrix& gain() const noexcept { return K_; }
  /// The initial policy K0 (library convention).
  const Matrix& initial_gain() const noexcept { return K0_; }
  const Status& status() const noexcept { return status_; }
  const Options& options() const noexcept { return opt_; }
  /// N, the regression rows per interval.
  Eigen::Index measurements() const noexcept { return N_; }
  /// n(n+1)/2, the unknowns of P.
  Eigen::Index unknowns() const noexcept { return p_; }

 protected:
  void compute_control(const Input& in, Eigen::Ref<Vector> u) override {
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

  /// The safe law u = -K0 x (the initial stabilising policy).
  void fallback_control(const Input& in, Eigen::Ref<Vector> u) override {
    u.noalias() = -K0_ * in.state;
    u_prev_ = u;
  }

  void do_reset() override {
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

 private:
  template <typename DB>
  static Eigen::Index checked_rows(const Eigen::MatrixBase<DB>& B) {
    if (B.rows() == 0) throw DimensionError("B", "must have at least one row");
    return B.rows();
  }

  void update_weight() {
    // W = Q + K' R K: the running-cost weight of the policy u = -K x.
    RK_.noalias() = R_ * K_;
    W_ = Q_;
    W_.noalias() += K_.transpose() * RK_;
  }

  void start_interval(Scalar t, const Eigen::Ref<const Vector>& x) {
    X_.col(0) = x;
    k_ = 1;
    acc_ = Scalar(0);
    t_meas_ = t;
  }

  void discard_interval(Scalar t, const Eigen::Ref<const Vector>& x) {
    if (k_ > 1) {
      ++status_.discarded_intervals;
      status_.last_outcome = IntervalOutcome::Discarded;
    }
    start_interval(t, x);
  }

  void set_policy(const Matrix& K) {
    K_ = K;
    update_weight();
  }

  void restart_learning(bool from_initial) {
    status_.learning = true;
    status_.iterations_since_restart = 0;
    have_theta_ = false;
    if (from_initial) set_policy(K0_);
  }

  // Identification of P_i (Eqs. (4.35)-(4.39), (5.103)) and Algorithm 4.1's
  // decision. O(N p^2) with p = n(n+1)/2; no allocation.
  void process_interval() {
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
      // Holding: change detection only (thesis-notes item 9).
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

  // Policy improvement, Eq. (4.17) in the library sign: K = R^-1 B' P.
  void improve() {
    Knew_.noalias() = RinvBt_ * P_;
    if (!Knew_.allFinite()) {
      fail(IntervalOutcome::NonFiniteResult, FallbackReason::SolverFailed);
      return;
    }
    set_policy(Knew_);
    ++status_.policy_updates;
  }

  void reject(IntervalOutcome o) {
    ++status_.rejected_intervals;
    status_.last_outcome = o;
    this->set_fallback(FallbackReason::ExcitationTooLow);
  }

  void fail(IntervalOutcome o, FallbackReason r) {
    status_.last_outcome = o;
    this->set_fallback(r);
  }

  Options opt_;
  Eigen::Index n_ = 0, p_ = 0, N_ = 0;
  Matrix Q_, R_, K0_, RinvBt_, K_, W_, RK_;
  Matrix X_;              // n x (N + 1) measured states of the interval
  Vector qv_;             // N cost integrals
  Matrix G_;              // N x p regression matrix (Gamma(t_i) - Gamma(t_i + dt))
  Vector rhs_, scale_, y_, theta_;
  Matrix Rinv_;           // p x p, R^-1 for the condition number
  Eigen::ColPivHouseholderQR<Matrix> qr_;
  Matrix P_, Pprev_, Pref_, Knew_;
  Eigen::LLT<Matrix> llt_;
  Vector x_prev_, wx_, u_prev_;
  Scalar t_prev_ = 0, t_meas_ = 0, acc_ = 0;
  Eigen::Index k_ = 0;
  long long last_seen_update_ = -1;
  bool have_prev_ = false, have_theta_ = false;
  Status status_;
};

}  // namespace adastab
