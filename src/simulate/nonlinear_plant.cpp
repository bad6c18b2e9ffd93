// NonlinearPlant<double> (adastab/simulate/nonlinear_plant.hpp): the member
// definitions and the one instantiation. Component adastab::simulation.
#include "adastab/simulate/nonlinear_plant.hpp"

#include <utility>

namespace adastab {
namespace simulate {

template <typename Scalar>
NonlinearPlant<Scalar>::NonlinearPlant(Eigen::Index n, Eigen::Index m, Eigen::Index nz, Dynamics f,
                                       const CvodeOptions& options)
    : NonlinearPlant(n, m, nz, n, std::move(f), identity_output(), options) {}

template <typename Scalar>
NonlinearPlant<Scalar>::NonlinearPlant(Eigen::Index n, Eigen::Index m, Eigen::Index nz, Eigen::Index ny,
                                       Dynamics f, Output g, const CvodeOptions& options)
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

template <typename Scalar>
const char* NonlinearPlant<Scalar>::name() const noexcept {
  return "NonlinearPlant";
}

template <typename Scalar>
void NonlinearPlant<Scalar>::set_options(const CvodeOptions& options) {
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

template <typename Scalar>
void NonlinearPlant<Scalar>::set_cost_absolute_tolerance(double atol) {
  require_positive("atol", atol);
  cost_atol_ = atol;
  set_options(options_);
}

template <typename Scalar>
void NonlinearPlant<Scalar>::set_jacobian(StateJacobian J) {
  jac_ = std::move(J);
  integ_->set_jacobian(jac_ ? jacobian_callback() : CvodeIntegrator::Jacobian());
}

template <typename Scalar>
void NonlinearPlant<Scalar>::set_dynamics(Dynamics f) {
  if (!f) throw InvalidArgument("f", "must be a callable dx = f(t, x, u, z)");
  f_ = std::move(f);
}

template <typename Scalar>
CvodeStats NonlinearPlant<Scalar>::integrator_stats() const {
  return integ_->stats();
}

template <typename Scalar>
void NonlinearPlant<Scalar>::derivative(Scalar t, const ConstRef& x, const ConstRef& u, const ConstRef& z,
                                        Eigen::Ref<Vector> dx) const {
  f_(t, x, u, z, dx);
}

template <typename Scalar>
Scalar NonlinearPlant<Scalar>::do_advance(Scalar t, Scalar h, const ConstRef& u, const ConstRef& z0,
                                          const ConstRef& z1, Eigen::Ref<Vector> x) {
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

template <typename Scalar>
void NonlinearPlant<Scalar>::do_output(Scalar t, const ConstRef& x, const ConstRef& u, const ConstRef& z,
                                       Eigen::Ref<Vector> y) const {
  g_(t, x, u, z, y);
}

template <typename Scalar>
auto NonlinearPlant<Scalar>::identity_output() -> Output {
  return [](Scalar, const ConstRef& x, const ConstRef&, const ConstRef&, Eigen::Ref<Vector> y) { y = x; };
}

template <typename Scalar>
void NonlinearPlant<Scalar>::rhs(double t, const Eigen::Ref<const Vector>& y, Eigen::Ref<Vector> dy) {
  const Eigen::Index n = this->state_size();
  z_ = z0_ + (t - t_begin_) * dz_;
  f_(t, y.head(n), u_, z_, dy.head(n));
  Qx_.noalias() = this->cost_Q() * y.head(n);
  dy(n) = y.head(n).dot(Qx_);
}

template <typename Scalar>
CvodeIntegrator::Jacobian NonlinearPlant<Scalar>::jacobian_callback() {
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

template class NonlinearPlant<double>;

}  // namespace simulate
}  // namespace adastab
