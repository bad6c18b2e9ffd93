#pragma once
// adastab/plants/damaged_oscillators_impl.hpp -- the template bodies of damaged_oscillators.hpp (Eqs. (5.95)-(5.104)).

#include <Eigen/Dense>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "adastab/control/policy_iteration.hpp"
#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/discretize/zoh.hpp"
#include "adastab/linalg/riccati.hpp"
#include "adastab/plants/damaged_oscillators.hpp"

namespace adastab {
namespace plants {

template <typename Scalar>
void OscillatorParameters<Scalar>::validate() const {
  auto pos = [](const char* name, Scalar v) {
    if (!(std::isfinite(static_cast<double>(v)) && v > Scalar(0))) throw InvalidArgument(name, "must be finite and > 0");
  };
  pos("OscillatorParameters::m1", m1);
  pos("OscillatorParameters::m2", m2);
  pos("OscillatorParameters::k1", k1);
  pos("OscillatorParameters::k2", k2);
  pos("OscillatorParameters::k3", k3);
  if (!(std::isfinite(static_cast<double>(k3_damaged)) && k3_damaged >= Scalar(0)))
    throw InvalidArgument("OscillatorParameters::k3_damaged", "must be finite and >= 0");
  pos("OscillatorParameters::Ts", Ts);
  if (!(std::isfinite(static_cast<double>(T_end)) && T_end > Ts))
    throw InvalidArgument("OscillatorParameters::T_end", "must be finite and > Ts");
  require_size("OscillatorParameters::x0", x0, 4, 1);
  require_finite("OscillatorParameters::x0", x0);
  require_size("OscillatorParameters::Q", Q, 4, 4);
  require_finite("OscillatorParameters::Q", Q);
  require_positive_definite("OscillatorParameters::Q", Q);
  pos("OscillatorParameters::R", R);
}

template <typename Scalar>
DamagedOscillators<Scalar>::DamagedOscillators(const OscillatorParameters<Scalar>& params) : p_(params) {
  p_.validate();
}

template <typename Scalar>
auto DamagedOscillators<Scalar>::mass_matrix() const -> Matrix {
  Matrix M = Matrix::Zero(2, 2);
  M(0, 0) = p_.m1;
  M(1, 1) = p_.m2;
  return M;
}

template <typename Scalar>
auto DamagedOscillators<Scalar>::stiffness_matrix(Scalar k3) const -> Matrix {
  check_k3(k3);
  Matrix K(2, 2);
  K << p_.k1 + p_.k2, -p_.k2, -p_.k2, p_.k2 + k3;
  return K;
}

template <typename Scalar>
auto DamagedOscillators<Scalar>::A(Scalar k3) const -> Matrix {
  const Matrix K = stiffness_matrix(k3);
  Matrix Am = Matrix::Zero(4, 4);
  Am.topRightCorner(2, 2).setIdentity();
  Am.row(2).head(2) = -K.row(0) / p_.m1;
  Am.row(3).head(2) = -K.row(1) / p_.m2;
  return Am;
}

template <typename Scalar>
auto DamagedOscillators<Scalar>::B() const -> Matrix {
  Matrix Bm = Matrix::Zero(4, 1);
  Bm(3, 0) = Scalar(1) / p_.m2;
  return Bm;
}

template <typename Scalar>
auto DamagedOscillators<Scalar>::R() const -> Matrix {
  return Matrix::Constant(1, 1, p_.R);
}

template <typename Scalar>
auto DamagedOscillators<Scalar>::K0_thesis() -> Matrix {
  Matrix K(1, 4);
  K << Scalar(0), Scalar(0), Scalar(0), Scalar(-4);
  return K;
}

template <typename Scalar>
auto DamagedOscillators<Scalar>::K0() -> Matrix {
  return PolicyIteration<Scalar>::from_thesis_gain(K0_thesis());
}

template <typename Scalar>
PolicyIterationOptions<Scalar> DamagedOscillators<Scalar>::policy_iteration_options() {
  PolicyIterationOptions<Scalar> o;
  o.measurement_spacing = Scalar(0.165);
  o.measurements = 10;
  o.eps_stop = Scalar(1e-3);
  o.eps_start = Scalar(0.05);
  o.restart = PolicyRestart::InitialPolicy;
  return o;
}

template <typename Scalar>
auto DamagedOscillators<Scalar>::lqr_gain(Scalar k3) const -> Matrix {
  return linalg::solve_care(A(k3), B(), Q(), R()).K;
}

template <typename Scalar>
Scalar DamagedOscillators<Scalar>::feedback_cost(Scalar k3, const Matrix& K, Scalar duration,
                                                 const Vector& x_init) const {
  require_size("K", K, 1, 4);
  require_finite("K", K);
  require_size("x_init", x_init, 4, 1);
  require_finite("x_init", x_init);
  if (!(std::isfinite(static_cast<double>(duration)) && duration >= Scalar(0)))
    throw InvalidArgument("duration", "must be finite and >= 0");
  if (duration == Scalar(0)) return Scalar(0);
  const Matrix Acl = A(k3) - B() * K;
  const Matrix W = Q() + K.transpose() * R() * K;
  const int steps = static_cast<int>(std::ceil(static_cast<double>(duration / Scalar(0.1))));
  const Scalar dt = duration / Scalar(steps);
  const auto d = discretize::zoh_cost(Acl, Matrix::Zero(4, 1), W, Matrix::Zero(1, 1), dt);
  Vector x = x_init;
  Scalar J = Scalar(0);
  for (int k = 0; k < steps; ++k) {
    J += x.dot(d.Qd * x);
    x = d.Ad * x;
  }
  return J;
}

template <typename Scalar>
CostSplit<Scalar> DamagedOscillators<Scalar>::fixed_gain_costs(const Matrix& K) const {
  CostSplit<Scalar> c;
  c.before = feedback_cost(p_.k3, K, p_.Ts, p_.x0);
  Vector x_ts = p_.x0;
  if (!p_.reset_state_at_damage) {
    const Matrix Acl = A(p_.k3) - B() * K;
    x_ts = (Acl * p_.Ts).exp() * p_.x0;
  }
  c.after = feedback_cost(p_.k3_damaged, K, p_.T_end - p_.Ts, x_ts);
  return c;
}

template <typename Scalar>
void DamagedOscillators<Scalar>::check_k3(Scalar k3) {
  if (!(std::isfinite(static_cast<double>(k3)) && k3 >= Scalar(0)))
    throw InvalidArgument("k3", "must be finite and >= 0");
}

}  // namespace plants
}  // namespace adastab
