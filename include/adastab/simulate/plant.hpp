// adastab/simulate/plant.hpp -- the plant interface driven by the sampled-data
// loop (simulate/loop.hpp).
//
// Model
// -----
// A plant is a continuous-time system
//     x'(t) = f(t, x, u, z),      y(t) = g(t, x, u, z),
// with state x (n), control input u (m), external disturbance input z (n_z)
// and sensor outputs y (n_y). The loop holds u constant over each sample
// (zero-order hold, thesis Eq. (3.21)); z is passed as its values at both ends
// of the interval and enters the plant linearly interpolated between them
// (first-order hold; the loop passes z_end = z_begin for a held disturbance):
//     z(t + s) = z_begin + (s / h) (z_end - z_begin),   0 <= s <= h.
// A forcing that is a known continuous function of time (e.g. the moving load
// of Eq. (5.77)) belongs inside f(t, ...) instead, where it is integrated
// exactly.
//
// The one operation the loop needs is advance(t, h, u, z_begin, z_end): move
// the plant's own state from t to t + h and return the exact integrals over
// [t, t + h] of the metric weights set by set_cost_weights():
//     state_cost = int x'Q x dt,                               (J_x increments)
//     input_cost = int (u + u_off)' R (u + u_off) dt = h (u + u_off)' R (u + u_off)
// (the second is exact because u is held). Implementations:
//   * LinearPlant (linear_plant.hpp): exact matrix exponentials, is_linear();
//   * NonlinearPlant (nonlinear_plant.hpp): a user's f as a lambda, integrated
//     by SUNDIALS CVODE (BDF, Newton, dense LU) with the cost as a quadrature;
//   * any user class deriving from Plant that advances itself (an external
//     stepping plant, e.g. a sparse finite-element model with its own
//     implicit integrator): implement do_advance() and do_output(), and
//     document how its state_cost is integrated.
// The plant owns its state: state() is x at the current time; set_state()
// replaces it (a state reset, thesis Sec. 5.4) and tells the integrator that
// the trajectory restarts. After changing a plant's parameters call
// notify_discontinuity() (the loop does so after every event).
//
// Preconditions (checked; the exception names the argument)
// ---------------------------------------------------------
//  n >= 1, m, n_z, n_y >= 0; every vector passed has its declared size and
//  finite entries where stated; h finite and > 0; Q n x n and R m x m
//  symmetric positive semidefinite with finite entries; u_offset empty or m.
// @throws adastab::DimensionError   wrong sizes.
// @throws adastab::InvalidArgument  non-finite entries, h <= 0, Q/R not PSD.
// @throws adastab::NumericalError   (from advance) the integrator failed.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"

namespace adastab {
namespace simulate {

/// Exact integrals over one advance() interval.
template <typename Scalar>
struct StepCost {
  Scalar state_cost = Scalar(0);  ///< int x'Q x dt
  Scalar input_cost = Scalar(0);  ///< int (u + u_off)' R (u + u_off) dt
};

/// The plant interface (see the header comment).
template <typename Scalar>
class Plant {
 public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using ConstRef = Eigen::Ref<const Vector>;

  virtual ~Plant() = default;
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  Eigen::Index state_size() const noexcept { return n_; }
  Eigen::Index input_size() const noexcept { return m_; }
  Eigen::Index disturbance_size() const noexcept { return nz_; }
  Eigen::Index output_size() const noexcept { return ny_; }
  virtual const char* name() const noexcept;
  /// True when f and g are linear time-invariant in (x, u, z) (advanced exactly).
  virtual bool is_linear() const noexcept;

  /// x at the current time.
  const Vector& state() const noexcept { return x_; }
  /// Replaces the state (initial condition or a reset at an event time).
  /// @throws DimensionError, InvalidArgument (non-finite entry).
  void set_state(const ConstRef& x);

  /// Metric weights of the integrals returned by advance():
  /// J_x = int x'Q x dt, E_u = int (u + u_offset)' R (u + u_offset) dt.
  /// Defaults: Q = I_n, R = I_m, u_offset = 0.
  /// @throws DimensionError, InvalidArgument (non-finite, not symmetric PSD).
  void set_cost_weights(const Matrix& Q, const Matrix& R, const Vector& u_offset = Vector());
  const Matrix& cost_Q() const noexcept { return Q_; }
  const Matrix& cost_R() const noexcept { return R_; }
  const Vector& cost_u_offset() const noexcept { return u_offset_; }

  /// Advances state() from t to t + h with u held and z first-order held
  /// between z_begin and z_end; returns the exact metric integrals over the
  /// interval. @throws DimensionError, InvalidArgument, NumericalError.
  StepCost<Scalar> advance(Scalar t, Scalar h, const ConstRef& u, const ConstRef& z_begin,
                           const ConstRef& z_end);

  /// Sensor outputs y = g(t, x, u, z) at the current state.
  /// @throws DimensionError.
  void output(Scalar t, const ConstRef& u, const ConstRef& z, Eigen::Ref<Vector> y) const;

  /// Continuous dynamics dx = f(t, x, u, z), for plants that have them (an
  /// external stepping plant may not: it throws InvalidArgument).
  virtual void derivative(Scalar t, const ConstRef& x, const ConstRef& u, const ConstRef& z,
                          Eigen::Ref<Vector> dx) const;

  /// Tells the plant that its parameters changed (an event): an integrator
  /// with history restarts, a cached exponential is recomputed.
  void notify_discontinuity() { on_discontinuity(); }

  /// Precomputes what a step of length h needs (LinearPlant: the
  /// exponentials), so that the stepping loop does not allocate. The loop
  /// calls it before the first step. @throws InvalidArgument (h <= 0).
  virtual void prepare(Scalar h);

 protected:
  Plant(Eigen::Index n, Eigen::Index m, Eigen::Index nz, Eigen::Index ny);

  /// Advances x (the plant's state, passed in) from t to t + h; returns
  /// int_t^{t+h} x'Q x dt with Q = cost_Q(). Must not allocate after the
  /// first call with a given h (the loop's hot path).
  virtual Scalar do_advance(Scalar t, Scalar h, const ConstRef& u, const ConstRef& z_begin,
                            const ConstRef& z_end, Eigen::Ref<Vector> x) = 0;
  /// y = g(t, x, u, z) (y has output_size()).
  virtual void do_output(Scalar t, const ConstRef& x, const ConstRef& u, const ConstRef& z,
                         Eigen::Ref<Vector> y) const = 0;
  /// The trajectory restarts (state reset, parameter change).
  virtual void on_discontinuity();
  /// cost_Q()/cost_R() changed.
  virtual void on_cost_weights_changed();

 private:
  Eigen::Index n_, m_, nz_, ny_;
  Vector x_;
  Matrix Q_, R_;
  Vector u_offset_;
  Vector u_work_, Ru_work_;
};

}  // namespace simulate
}  // namespace adastab

#include "adastab/simulate/plant_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace simulate {
extern template class Plant<double>;
}  // namespace simulate
}  // namespace adastab
