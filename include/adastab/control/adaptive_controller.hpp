// adastab/control/adaptive_controller.hpp -- the one interface every
// controller implements (the four adaptive methods of the thesis, Sec. 3.2-3.4
// and Chapter 4, and every comparator).
//
// Per sampling instant t_i = i h the controller is fed a ControllerInput
// (time, plant state measured or estimated, measured disturbance samples,
// measured disturbance parameters gamma, optionally the measured running-cost
// integral since the previous instant, and the sensor outputs y for
// output-feedback controllers) and returns the control u(t_i) that is held
// until t_{i+1} (zero-order hold).
//
// State feedback vs output feedback: a state-feedback controller has
// state_size() = n and measurement_size() = 0; an output-feedback controller
// (LQG, H-infinity) estimates the state itself, so state_size() = 0 (it never
// reads in.state) and measurement_size() = n_y.
//
// Contract enforced here for every controller (non-virtual interface):
//  * update() checks the sizes of the input (DimensionError: a programming
//    error that the caller can avoid) and never returns a non-finite control:
//    a non-finite input or a non-finite computed control switches to the
//    controller's defined fallback law, recorded in diagnostics();
//  * a non-finite disturbance or parameter sample with a finite state (a dead
//    disturbance sensor) does not open the loop: the controller's
//    state-feedback law is applied (state_feedback_fallback(); for the AR
//    controllers the plant LQR of Eq. (3.29)), reported as
//    NonFiniteDisturbance. Only a non-finite time, state or measurement, on
//    which no law can be evaluated, holds the last control (NonFiniteInput);
//  * the optional saturation limits are applied to every control;
//  * the time of each update (and the worst so far) is measured;
//  * after construction update() performs no heap allocation (every buffer,
//    including the diagnostics, is sized by the constructor).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"

namespace adastab {

/// Why a controller is not applying its nominal (adaptive) law.
enum class FallbackReason {
  None,                     ///< nominal law active
  IdentificationNotReady,   ///< fewer than S_min disturbance samples (Alg. 3.1 steps 1-7)
  NoDisturbanceModel,       ///< identification gave no usable model (rank-deficient window)
  SolverFailed,             ///< a matrix-equation solve threw; the last valid law is kept
  NonFiniteInput,           ///< time/state/measurement sample not finite; last control held
  NonFiniteDisturbance,     ///< disturbance/parameter sample not finite, state finite: state-feedback law
  NonFiniteControl,         ///< the computed control was not finite; fallback law applied
  ExcitationTooLow,         ///< policy iteration: interval not informative enough (guard)
  AssumptionViolated,       ///< e.g. the base control of Assumption 3.5 not stabilising
  /// The gain of the required alpha shift would destabilise the plant,
  /// rho(Ad - Bd K_x) >= 1 (DARE(alpha Ad, alpha Bd) only makes alpha (Ad - Bd K_x)
  /// stable); the nearest stabilising alpha above it is applied.
  DestabilisingGain,
  /// The alpha shift the identified model requires, beta / rho(A_z), lies
  /// below the controller's alpha_min (rho > beta / alpha_min): no law is
  /// cached or allowed for it; the last valid law is kept. Not a solver
  /// failure: the model is (spuriously or truly) too unstable for the shift.
  AlphaBelowMinimum,
};

/// Number of FallbackReason values; their integer codes are 0 .. count - 1 in
/// the order declared above (None = 0), stable across releases: the
/// simulation's diagnostics record and the study files write the code.
constexpr int fallback_reason_count = 11;
static_assert(static_cast<int>(FallbackReason::AlphaBelowMinimum) + 1 == fallback_reason_count,
              "a new FallbackReason goes last and raises fallback_reason_count");

/// Human-readable name of a FallbackReason (static storage, no allocation).
const char* to_string(FallbackReason r) noexcept;
/// Identifier of a FallbackReason for file keys ("none",
/// "identification_not_ready", ..., "alpha_below_minimum"): snake_case of the
/// enumerator, stable across releases (static storage, no allocation).
const char* to_key(FallbackReason r) noexcept;

namespace detail {
// True for a vector or matrix object passed as an rvalue (a temporary): a view
// of it would dangle as soon as the full expression that made it ends.
template <typename T>
constexpr bool is_temporary_object() {
  using D = std::decay_t<T>;
  return !std::is_lvalue_reference<T>::value && std::is_base_of<Eigen::PlainObjectBase<D>, D>::value;
}
}  // namespace detail

/// One sampling instant's measurements.
///
/// Each vector is an `Eigen::Ref<const Vector>` constructed directly from the
/// argument, which is what keeps it valid for as long as the input exists:
///  * a named vector, a `Map`, or a contiguous block of one (`head()`,
///    `segment()`, `col()`) is viewed without a copy, so it must outlive the
///    input (it is the caller's own object), and binding allocates nothing;
///  * an expression (`x * 2.0`, `Vector::Ones(n)`) or a non-contiguous block (a
///    row of a column-major matrix) is evaluated into storage owned by the
///    input's own member (one allocation, at construction, in the caller);
///  * a temporary vector (`Vector(x)`, a function's return value) does not
///    compile: the view would point into an object destroyed at the end of the
///    statement. Name it, or pass `empty()` for an unmeasured channel.
/// The input is neither copyable nor movable, so no copy can point into the
/// storage of an input that is gone (construct it in place; functions that
/// return one rely on C++17's guaranteed elision).
template <typename Scalar>
struct ControllerInput {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using View = Eigen::Ref<const Vector>;

  template <typename X, typename Z = const Vector&, typename G = const Vector&, typename Y = const Vector&,
            std::enable_if_t<!detail::is_temporary_object<X>() && !detail::is_temporary_object<Z>() &&
                                 !detail::is_temporary_object<G>() && !detail::is_temporary_object<Y>(),
                             int> = 0>
  ControllerInput(Scalar t, X&& x, Z&& z = empty(), G&& g = empty(),
                  Scalar cost = std::numeric_limits<Scalar>::quiet_NaN(), Y&& y = empty())
      : time(t),
        state(std::forward<X>(x)),
        disturbance(std::forward<Z>(z)),
        parameters(std::forward<G>(g)),
        running_cost(cost),
        measurement(std::forward<Y>(y)) {}

  ControllerInput(const ControllerInput&) = delete;
  ControllerInput& operator=(const ControllerInput&) = delete;

  /// Input of an output-feedback controller: sensor outputs y and measured
  /// disturbance samples z, no state.
  template <typename Y, typename Z = const Vector&,
            std::enable_if_t<!detail::is_temporary_object<Y>() && !detail::is_temporary_object<Z>(), int> = 0>
  static ControllerInput output_feedback(Scalar t, Y&& y, Z&& z = empty()) {
    return ControllerInput(t, empty(), std::forward<Z>(z), empty(), std::numeric_limits<Scalar>::quiet_NaN(),
                           std::forward<Y>(y));
  }

  Scalar time;        ///< t_i [s]
  View state;         ///< x(t_i), measured or estimated (size state_size())
  View disturbance;   ///< measured disturbance samples z_j(t_i) (size disturbance_size())
  View parameters;    ///< measured disturbance parameters gamma_i (size parameter_size())
  /// Measured integral of the running cost x'Qx + u'Ru over [t_{i-1}, t_i]
  /// (policy iteration, Eq. (4.31)); NaN when not measured.
  Scalar running_cost;
  View measurement;   ///< sensor outputs y(t_i) (size measurement_size(); output feedback only)

  /// An empty vector with static storage (a channel that is not measured).
  static const Vector& empty() {
    static const Vector e;
    return e;
  }
};

/// What a controller reports after each update. Sized at construction.
template <typename Scalar>
struct ControllerDiagnostics {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

  long long updates = 0;             ///< update() calls since construction / reset()
  int ar_order = 0;                  ///< total identified disturbance-model order (0: none)
  /// AR controllers: the order FPE selected for each disturbance channel
  /// (size disturbance_size(), sum = ar_order); valid while ar_order > 0
  /// (stale entries otherwise). Empty for controllers that identify nothing.
  Eigen::Matrix<int, Eigen::Dynamic, 1> channel_orders;
  Vector ar_coefficients;            ///< capacity n_max per channel; head(ar_order) valid
  /// Discrete AR controllers: rho(A_z) of the identified disturbance model
  /// (Eq. (3.37)), the quantity that drives the alpha shift; 0 without a model.
  Scalar disturbance_model_radius = 0;
  /// Discrete state feedback: rho(Ad - Bd K_x) of the applied state gain
  /// (< 1: the plant's closed loop is stable); LQG: the separated closed loop
  /// max(rho(Ad - Bd K), rho(Ad - L C)); 0 where not defined.
  Scalar closed_loop_radius = 0;
  /// Lyapunov switching (continuous time): max |lambda(F)| of the identified
  /// continuous disturbance model; 0 without a model.
  Scalar disturbance_model_modulus = 0;
  Scalar alpha = 1;                  ///< discrete (0,1] or continuous (<0) shift in use
  Matrix state_gain;                 ///< K_x: u = -K_x x - K_z x_z (m x n)
  Matrix disturbance_gain;           ///< K_z (m x n_z capacity); leftCols(ar_order) valid
  bool fallback_active = false;      ///< nominal law not applied this update
  FallbackReason fallback_reason = FallbackReason::None;
  long long fallback_count = 0;      ///< updates that used a fallback
  bool saturated = false;            ///< a saturation limit clipped the control
  const char* phase = "";            ///< controller-specific mode (e.g. "learning", "holding")
  double last_update_seconds = 0;    ///< wall time of the last update()
  double worst_update_seconds = 0;   ///< worst wall time since construction / reset()
};

/// The interface. Derived classes implement compute_control() (the nominal
/// law, which may itself select a fallback and say so through
/// set_fallback()) and fallback_control() (the defined safe law).
template <typename Scalar>
class AdaptiveController {
 public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Input = ControllerInput<Scalar>;
  using Diagnostics = ControllerDiagnostics<Scalar>;

  virtual ~AdaptiveController() = default;

  Eigen::Index state_size() const noexcept { return n_; }
  Eigen::Index input_size() const noexcept { return m_; }
  Eigen::Index disturbance_size() const noexcept { return nd_; }
  Eigen::Index parameter_size() const noexcept { return np_; }
  /// Sensor outputs read by an output-feedback controller (0: state feedback).
  Eigen::Index measurement_size() const noexcept { return ny_; }
  /// Short name, e.g. "ArLqrInfinite".
  virtual const char* name() const noexcept = 0;

  /// Computes the control for this sampling instant; the returned reference
  /// stays valid until the next update()/reset().
  /// @throws DimensionError when a vector of `in` has the wrong size.
  const Vector& update(const Input& in);

  /// Returns the controller to its state after construction.
  void reset();

  const Diagnostics& diagnostics() const noexcept { return diag_; }
  /// The control returned by the last update().
  const Vector& control() const noexcept { return u_; }

  /// Box limits lower <= u <= upper applied to every control (componentwise).
  /// @throws DimensionError on wrong sizes, InvalidArgument when lower > upper
  /// or an entry is NaN.
  void set_saturation(const Eigen::Ref<const Vector>& lower, const Eigen::Ref<const Vector>& upper);
  void clear_saturation() noexcept { saturate_ = false; }

 protected:
  AdaptiveController(Eigen::Index n, Eigen::Index m, Eigen::Index n_disturbances, Eigen::Index n_parameters);

  /// The nominal law: write u (size m). May call set_fallback() and write the
  /// fallback law instead. Must not allocate after construction.
  virtual void compute_control(const Input& in, Eigen::Ref<Vector> u) = 0;
  /// Output-feedback controllers declare their sensor count here (constructor).
  void set_measurement_size(Eigen::Index ny) noexcept { ny_ = ny; }

  /// The defined safe law (plant LQR, passive u0*, K0, ...).
  virtual void fallback_control(const Input& in, Eigen::Ref<Vector> u) = 0;
  /// The law applied when the time, state and measurement are finite but a
  /// disturbance or parameter sample is not (a dead sensor). Default: the
  /// defined safe law fallback_control(). A controller whose nominal law
  /// needs the disturbance overrides it with its state-feedback law (and, if
  /// it identifies the disturbance, restarts its window: the samples before
  /// and after the gap are not adjacent). Must not allocate.
  virtual void state_feedback_fallback(const Input& in, Eigen::Ref<Vector> u);
  /// Controller-specific part of reset().
  virtual void do_reset();

  void set_fallback(FallbackReason r) noexcept {
    diag_.fallback_active = true;
    diag_.fallback_reason = r;
  }
  Diagnostics& mutable_diagnostics() noexcept { return diag_; }
  const Vector& last_control() const noexcept { return u_last_; }

 private:
  void check_sizes(const Input& in) const;
  void apply_saturation() noexcept;

  Eigen::Index n_, m_, nd_, np_, ny_ = 0;
  Vector u_, u_last_;
  Vector lower_, upper_;
  bool saturate_ = false;
  bool has_control_ = false;  ///< an update() has produced a control since construction/reset
  Diagnostics diag_;
};

}  // namespace adastab

#include "adastab/control/adaptive_controller_impl.hpp"  // bodies: other Scalar types instantiate implicitly
namespace adastab { extern template class AdaptiveController<double>; }
