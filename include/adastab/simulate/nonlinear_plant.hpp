// adastab/simulate/nonlinear_plant.hpp -- a user-defined plant x' = f(t, x, u, z)
// (a lambda), y = g(t, x, u, z), integrated between samples by SUNDIALS CVODE
// (simulate/cvode_integrator.hpp: BDF, Newton, dense LU; stiff-capable).
//
// Per advance(t, h, u, z0, z1) the plant integrates the augmented system
//     x' = f(s, x, u, z(s)),   c' = x'Q x,   c(t) = 0,
//     z(s) = z0 + (s - t)/h (z1 - z0)             (first-order hold),
// from t to exactly t + h, restarting CVODE at t (the held u jumps at every
// sampling instant, so BDF history must not be carried across it). c(t + h)
// is the state-cost integral int x'Q x (thesis-notes item 11: the running cost
// is integrated with the plant, not summed from samples); it is under CVODE's
// error control with the absolute tolerance cost_absolute_tolerance, so its
// error is of the order of the tolerances (test_simulate_nonlinear_plant
// measures the change when they are tightened).
//
// f must write dx for the given arguments only (no hidden state that depends
// on the order of CVODE's calls: CVODE evaluates f at trial points and
// rejects steps). A known continuous forcing F(t) belongs in f.
//
// Scalar must be double (CVODE's realtype); LinearPlant covers other types.
//
// Preconditions (checked; the exception names the argument)
// ---------------------------------------------------------
//  n >= 1, m, nz, ny >= 0; f callable; g callable when ny is given; options
//  as in CvodeIntegrator (absolute_tolerances, when given, of size n);
//  cost_absolute_tolerance finite > 0.
// @throws adastab::DimensionError, adastab::InvalidArgument  bad arguments.
// @throws adastab::simulate::CvodeError (from advance())    CVODE failed.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <functional>
#include <memory>
#include <type_traits>

#include "adastab/simulate/cvode_integrator.hpp"
#include "adastab/simulate/plant.hpp"

namespace adastab {
namespace simulate {

template <typename Scalar = double>
class NonlinearPlant final : public Plant<Scalar> {
  static_assert(std::is_same<Scalar, realtype>::value,
                "NonlinearPlant integrates with SUNDIALS CVODE, whose realtype is double");
  using Base = Plant<Scalar>;

 public:
  using typename Base::ConstRef;
  using typename Base::Matrix;
  using typename Base::Vector;
  /// dx = f(t, x, u, z).
  using Dynamics = std::function<void(Scalar t, const ConstRef& x, const ConstRef& u,
                                      const ConstRef& z, Eigen::Ref<Vector> dx)>;
  /// y = g(t, x, u, z).
  using Output = std::function<void(Scalar t, const ConstRef& x, const ConstRef& u,
                                    const ConstRef& z, Eigen::Ref<Vector> y)>;
  /// J = df/dx (n x n) at (t, x, u, z); optional.
  using StateJacobian = std::function<void(Scalar t, const ConstRef& x, const ConstRef& u,
                                           const ConstRef& z, Eigen::Ref<Matrix> J)>;

  /// Plant with y = x (n_y = n).
  NonlinearPlant(Eigen::Index n, Eigen::Index m, Eigen::Index nz, Dynamics f,
                 const CvodeOptions& options = CvodeOptions())
      : NonlinearPlant(n, m, nz, n, std::move(f), identity_output(), options) {}

  /// Plant with outputs y = g(t, x, u, z) of size ny.
  NonlinearPlant(Eigen::Index n, Eigen::Index m, Eigen::Index nz, Eigen::Index ny, Dynamics f,
                 Output g, const CvodeOptions& options = CvodeOptions())
      : Base(n, m, nz, ny), f_(std::move(f)), g_(std::move(g)) {
    if (!f_) throw InvalidArgument("f", "must be a callable dx = f(t, x, u, z)");
    if (!g_) throw InvalidArgument("g", "must be a callable y = g(t, x, u, z)");
    u_ = Vector::Zero(m);
    z0_ = Vector::Zero(nz);
    dz_ = Vector::Zero(nz);
    z_ = Vector::Zero(nz);
    Qx_ = Vector::Zero(n);
    y_ = Vector::Zero(n + 1);
    Jx_ = Matrix::Zero(n, n);
    set_options(options);
  }

  const char* name() const noexcept override { return "NonlinearPlant"; }

  /// New integrator options (recreates the CVODE memory).
  /// @throws DimensionError, InvalidArgument.
  void set_options(const CvodeOptions& options) {
    const Eigen::Index n = this->state_size();
    if (options.absolute_tolerances.size() != 0)
      require_size("options.absolute_tolerances", options.absolute_tolerances, n, 1);
    CvodeOptions aug = options;
    // The cost component is integrated with the state (error-controlled).
    aug.absolute_tolerances.resize(n + 1);
    if (options.absolute_tolerances.size() != 0)
      aug.absolute_tolerances.head(n) = options.absolute_tolerances;
    else
      aug.absolute_tolerances.head(n).setConstant(options.absolute_tolerance);
    aug.absolute_tolerances(n) = cost_atol_;
    auto integ = std::make_unique<CvodeIntegrator>(
        n + 1, [this](double t, const Eigen::Ref<const Vector>& y, Eigen::Ref<Vector> dy) { rhs(t, y, dy); },
        aug, jac_ ? jacobian_callback() : CvodeIntegrator::Jacobian());
    integ_ = std::move(integ);
    options_ = options;
  }
  const CvodeOptions& options() const noexcept { return options_; }

  /// Absolute tolerance of the cost integral int x'Q x (default 1e-10).
  /// @throws InvalidArgument unless finite and > 0.
  void set_cost_absolute_tolerance(double atol) {
    require_positive("atol", atol);
    cost_atol_ = atol;
    set_options(options_);
  }

  /// Installs the analytic Jacobian df/dx (empty: CVODE's difference quotients).
  void set_jacobian(StateJacobian J) {
    jac_ = std::move(J);
    integ_->set_jacobian(jac_ ? jacobian_callback() : CvodeIntegrator::Jacobian());
  }

  /// Replaces f (a parameter change event; the integrator restarts anyway).
  void set_dynamics(Dynamics f) {
    if (!f) throw InvalidArgument("f", "must be a callable dx = f(t, x, u, z)");
    f_ = std::move(f);
  }

  CvodeStats integrator_stats() const { return integ_->stats(); }

  void derivative(Scalar t, const ConstRef& x, const ConstRef& u, const ConstRef& z,
                  Eigen::Ref<Vector> dx) const override {
    f_(t, x, u, z, dx);
  }

 protected:
  Scalar do_advance(Scalar t, Scalar h, const ConstRef& u, const ConstRef& z0, const ConstRef& z1,
                    Eigen::Ref<Vector> x) override {
    const Eigen::Index n = this->state_size();
    t_begin_ = t;
    u_ = u;
    z0_ = z0;
    dz_ = (z1 - z0) / h;
    y_.head(n) = x;
    y_(n) = Scalar(0);
    integ_->reinit(t, y_);
    integ_->integrate_to(t + h, y_);
    x = y_.head(n);
    return std::max(Scalar(0), y_(n));
  }

  void do_output(Scalar t, const ConstRef& x, const ConstRef& u, const ConstRef& z,
                 Eigen::Ref<Vector> y) const override {
    g_(t, x, u, z, y);
  }

 private:
  static Output identity_output() {
    return [](Scalar, const ConstRef& x, const ConstRef&, const ConstRef&, Eigen::Ref<Vector> y) { y = x; };
  }

  void rhs(double t, const Eigen::Ref<const Vector>& y, Eigen::Ref<Vector> dy) {
    const Eigen::Index n = this->state_size();
    z_ = z0_ + (t - t_begin_) * dz_;
    f_(t, y.head(n), u_, z_, dy.head(n));
    Qx_.noalias() = this->cost_Q() * y.head(n);
    dy(n) = y.head(n).dot(Qx_);
  }

  CvodeIntegrator::Jacobian jacobian_callback() {
    return [this](double t, const Eigen::Ref<const Vector>& y, Eigen::Ref<Eigen::MatrixXd> J) {
      const Eigen::Index n = this->state_size();
      z_ = z0_ + (t - t_begin_) * dz_;
      jac_(t, y.head(n), u_, z_, Jx_);
      J.topLeftCorner(n, n) = Jx_;
      J.col(n).setZero();
      Qx_.noalias() = this->cost_Q() * y.head(n);
      J.row(n).head(n) = Scalar(2) * Qx_.transpose();  // d(x'Qx)/dx, Q symmetric
    };
  }

  Dynamics f_;
  Output g_;
  StateJacobian jac_;
  CvodeOptions options_;
  double cost_atol_ = 1e-10;
  std::unique_ptr<CvodeIntegrator> integ_;
  Scalar t_begin_ = Scalar(0);
  Vector u_, z0_, dz_, z_, Qx_, y_;
  Matrix Jx_;
};

}  // namespace simulate
}  // namespace adastab
