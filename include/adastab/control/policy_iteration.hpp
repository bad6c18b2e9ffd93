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
// have passed since the previous measurement (docs/interpretations.md#measurement-times: states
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
//   * holding (docs/interpretations.md#learning-and-holding): only the change test
//     ||P_i - P_ref||_F >= eps_start ||P_ref||_F is made (P_ref: the value
//     function at convergence); a change restarts learning from K0 (the
//     thesis, Sec. 4.2 and Alg. 4.1 line 10) or, as an option, from the held
//     policy.
// Excitation guard (docs/interpretations.md#excitation-guard): an interval whose equilibrated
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

/// Human-readable name of an IntervalOutcome (static storage, no allocation).
const char* to_string(IntervalOutcome o) noexcept;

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
    init(B.derived(), Q.derived(), R.derived(), K0.derived());
  }

  const char* name() const noexcept override;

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
  void compute_control(const Input& in, Eigen::Ref<Vector> u) override;

  /// The safe law u = -K0 x (the initial stabilising policy).
  void fallback_control(const Input& in, Eigen::Ref<Vector> u) override;

  void do_reset() override;

 private:
  template <typename DB>
  static Eigen::Index checked_rows(const Eigen::MatrixBase<DB>& B) {
    if (B.rows() == 0) throw DimensionError("B", "must have at least one row");
    return B.rows();
  }

  /// The constructor's checks and sizing on dense operands.
  void init(const Eigen::Ref<const Matrix>& B, const Eigen::Ref<const Matrix>& Q, const Eigen::Ref<const Matrix>& R,
            const Eigen::Ref<const Matrix>& K0);

  void update_weight();

  void start_interval(Scalar t, const Eigen::Ref<const Vector>& x);

  void discard_interval(Scalar t, const Eigen::Ref<const Vector>& x);

  void set_policy(const Matrix& K);

  void restart_learning(bool from_initial);

  // Identification of P_i (Eqs. (4.35)-(4.39), (5.103)) and Algorithm 4.1's
  // decision. O(N p^2) with p = n(n+1)/2; no allocation.
  void process_interval();

  // Policy improvement, Eq. (4.17) in the library sign: K = R^-1 B' P.
  void improve();

  void reject(IntervalOutcome o);

  void fail(IntervalOutcome o, FallbackReason r);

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

#include "adastab/control/policy_iteration_impl.hpp"  // bodies: other Scalar types instantiate implicitly
namespace adastab { extern template class PolicyIteration<double>; }
