#pragma once
// adastab/identify/parametric_impl.hpp -- the member bodies of the parametric disturbance
// models (Algorithm 3.2, Eqs. (5.82)-(5.90); see parametric.hpp).

#include <Eigen/Dense>
#include <cmath>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/identify/parametric.hpp"

namespace adastab {
namespace identify {

// ---- ParametricDisturbanceModel ----------------------------------------------------

template <typename Scalar>
void ParametricDisturbanceModel<Scalar>::realise(const Eigen::Ref<const Vector>& gamma, Eigen::Ref<Matrix> A_z,
                                                 Eigen::Ref<Matrix> C_z, Eigen::Ref<Vector> x_z0) const {
  require_size("gamma", gamma, parameter_count(), 1);
  require_finite("gamma", gamma);
  require_size("A_z", A_z, state_dim(), state_dim());
  require_size("C_z", C_z, output_dim(), state_dim());
  require_size("x_z0", x_z0, state_dim(), 1);
  do_realise(gamma, A_z, C_z, x_z0);
}

template <typename Scalar>
auto ParametricDisturbanceModel<Scalar>::realisation(const Eigen::Ref<const Vector>& gamma) const
    -> ParametricRealisation<Scalar> {
  ParametricRealisation<Scalar> r;
  r.A_z = Matrix::Zero(state_dim(), state_dim());
  r.C_z = Matrix::Zero(output_dim(), state_dim());
  r.x_z0 = Vector::Zero(state_dim());
  r.domain = domain();
  realise(gamma, r.A_z, r.C_z, r.x_z0);
  return r;
}

// ---- MovingLoadModel ---------------------------------------------------------------

template <typename Scalar>
MovingLoadModel<Scalar>::MovingLoadModel(Eigen::Index modes, Scalar L, Scalar mu, Scalar P, Output output)
    : n_(modes), L_(L), mu_(mu), P_(P), output_(output) {
  if (modes < 1) throw InvalidArgument("modes", "must be >= 1");
  require_positive("L", L);
  require_positive("mu", mu);
  if (!std::isfinite(static_cast<double>(P))) throw InvalidArgument("P", "must be finite");
}

template <typename Scalar>
Eigen::Index MovingLoadModel<Scalar>::parameter_count() const {
  return 2;
}

template <typename Scalar>
Eigen::Index MovingLoadModel<Scalar>::state_dim() const {
  return 2 * n_;
}

template <typename Scalar>
Eigen::Index MovingLoadModel<Scalar>::output_dim() const {
  return output_ == Output::full ? 2 * n_ : n_;
}

template <typename Scalar>
TimeDomain MovingLoadModel<Scalar>::domain() const {
  return TimeDomain::continuous;
}

template <typename Scalar>
auto MovingLoadModel<Scalar>::modal_force(Scalar p) const -> Vector {
  Vector f = Vector::Zero(n_);
  if (!(p >= Scalar(0) && p < L_)) return f;
  const Scalar pi = Scalar(EIGEN_PI);
  for (Eigen::Index l = 1; l <= n_; ++l) f(l - 1) = -(P_ / mu_) * std::sin(Scalar(l) * pi * p / L_);
  return f;
}

template <typename Scalar>
void MovingLoadModel<Scalar>::do_realise(const Eigen::Ref<const Vector>& gamma, Eigen::Ref<Matrix> A_z,
                                         Eigen::Ref<Matrix> C_z, Eigen::Ref<Vector> x_z0) const {
  const Scalar pi = Scalar(EIGEN_PI);
  const Scalar p = gamma(0), v = gamma(1);
  const Scalar w1 = pi * v / L_;
  A_z.setZero();
  A_z.topRightCorner(n_, n_).setIdentity();
  for (Eigen::Index l = 1; l <= n_; ++l) A_z(n_ + l - 1, l - 1) = -(w1 * w1) * Scalar(l * l);
  C_z.setZero();
  const Eigen::Index row0 = output_ == Output::full ? n_ : 0;
  for (Eigen::Index l = 0; l < n_; ++l) C_z(row0 + l, l) = -P_ / mu_;
  x_z0.setZero();
  if (!(p >= Scalar(0) && p < L_)) return;  // load off the beam: zero force
  for (Eigen::Index l = 1; l <= n_; ++l) {
    const Scalar arg = Scalar(l) * pi * p / L_;
    x_z0(l - 1) = std::sin(arg);
    x_z0(n_ + l - 1) = Scalar(l) * w1 * std::cos(arg);
  }
}

// ---- SinusoidModel -----------------------------------------------------------------

template <typename Scalar>
SinusoidModel<Scalar>::SinusoidModel(Scalar h) : domain_(TimeDomain::discrete), h_(h) {
  require_positive("h", h);
}

template <typename Scalar>
Eigen::Index SinusoidModel<Scalar>::parameter_count() const {
  return 3;
}

template <typename Scalar>
Eigen::Index SinusoidModel<Scalar>::state_dim() const {
  return 2;
}

template <typename Scalar>
Eigen::Index SinusoidModel<Scalar>::output_dim() const {
  return 1;
}

template <typename Scalar>
TimeDomain SinusoidModel<Scalar>::domain() const {
  return domain_;
}

template <typename Scalar>
void SinusoidModel<Scalar>::do_realise(const Eigen::Ref<const Vector>& gamma, Eigen::Ref<Matrix> A_z,
                                       Eigen::Ref<Matrix> C_z, Eigen::Ref<Vector> x_z0) const {
  const Scalar w = gamma(0), a = gamma(1), phi = gamma(2);
  C_z(0, 0) = Scalar(1);
  C_z(0, 1) = Scalar(0);
  if (domain_ == TimeDomain::continuous) {
    A_z << Scalar(0), Scalar(1), -w * w, Scalar(0);
    x_z0 << a * std::sin(phi), a * w * std::cos(phi);
  } else {
    const Scalar c = std::cos(w * h_), s = std::sin(w * h_);
    A_z << c, s, -s, c;
    x_z0 << a * std::sin(phi), a * std::cos(phi);
  }
}

}  // namespace identify
}  // namespace adastab
