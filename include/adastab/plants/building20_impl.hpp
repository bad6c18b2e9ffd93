#pragma once
// adastab/plants/building20_impl.hpp -- the template bodies of building20.hpp (Eqs. (5.33)-(5.50)).

#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <utility>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/discretize/zoh.hpp"
#include "adastab/estimate/kalman.hpp"
#include "adastab/identify/shear_building_fit.hpp"
#include "adastab/io/ground_motion.hpp"
#include "adastab/plants/building20.hpp"
#include "adastab/simulate/linear_plant.hpp"
#include "adastab/simulate/loop.hpp"

namespace adastab {
namespace plants {

template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> drift_operator(Eigen::Index n) {
  if (n < 1) throw DimensionError("n", "must be >= 1");
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> Z = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>::Identity(n, n);
  for (Eigen::Index k = 1; k < n; ++k) Z(k, k - 1) = Scalar(-1);
  return Z;
}

template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> storey_force_operator(Eigen::Index n) {
  return drift_operator<Scalar>(n).transpose();
}

template <typename Scalar>
void Building20Model<Scalar>::validate() const {
  require_square("M", M);
  const Eigen::Index n = M.rows();
  if (n < 1) throw DimensionError("M", "must not be empty");
  require_size("K", K, n, n);
  require_size("C", C, n, n);
  require_finite("M", M);
  require_finite("K", K);
  require_finite("C", C);
  require_symmetric("M", M);
  require_symmetric("K", K);
  require_symmetric("C", C);
  require_positive_definite("M", M);
  actuator.validate();
  if (!(std::isfinite(force_unit) && force_unit > 0)) throw InvalidArgument("force_unit", "must be finite and > 0");
}

template <typename Scalar>
auto Building20Model<Scalar>::A() const -> Matrix {
  validate();
  const Eigen::Index n = floors();
  const Matrix Minv = M.inverse();  // 20 x 20, SPD: harmless
  const Matrix Z1 = drift_operator<Scalar>(n);
  Matrix a = Matrix::Zero(3 * n, 3 * n);
  a.block(0, n, n, n).setIdentity();
  a.block(n, 0, n, n) = -Minv * K;
  a.block(n, n, n, n) = -Minv * C;
  const Scalar s = Scalar(force_unit);
  a.block(n, 2 * n, n, n) = (Scalar(actuator.per_storey) * s) * Minv * Z1.transpose();
  a.block(2 * n, 0, n, n) = -(Scalar(actuator.a1) / s) * Z1;
  a.block(2 * n, n, n, n) = -(Scalar(actuator.a2) / s) * Z1;
  a.block(2 * n, 2 * n, n, n) = -Scalar(actuator.a3) * Matrix::Identity(n, n);
  return a;
}

template <typename Scalar>
auto Building20Model<Scalar>::B() const -> Matrix {
  validate();
  const Eigen::Index n = floors();
  Matrix b = Matrix::Zero(3 * n, n);
  b.block(2 * n, 0, n, n) = (Scalar(actuator.a1) / Scalar(force_unit)) * Matrix::Identity(n, n);
  return b;
}

template <typename Scalar>
auto Building20Model<Scalar>::Bz() const -> Matrix {
  validate();
  const Eigen::Index n = floors();
  Matrix b = Matrix::Zero(3 * n, 1);
  b.block(n, 0, n, 1).setConstant(Scalar(-1));
  return b;
}

template <typename Scalar>
auto Building20Model<Scalar>::Cy() const -> Matrix {
  return A().middleRows(floors(), floors());
}

template <typename Scalar>
auto Building20Model<Scalar>::energy_weight() const -> Matrix {
  validate();
  const Eigen::Index n = floors();
  Matrix Q = Matrix::Zero(3 * n, 3 * n);
  Q.block(0, 0, n, n) = K / Scalar(2);
  Q.block(n, n, n, n) = M / Scalar(2);
  return Q;
}

template <typename Scalar>
auto Building20Model<Scalar>::control_weight(Scalar r) const -> Matrix {
  require_positive("r", r);
  return r * Matrix::Identity(floors(), floors());
}

template <typename Scalar>
auto Building20Model<Scalar>::linear_plant() const -> simulate::LinearPlant<Scalar> {
  const Eigen::Index n = floors();
  return simulate::LinearPlant<Scalar>(A(), B(), Bz(), Cy(), Matrix::Zero(n, n), Matrix::Zero(n, 1));
}

template <typename Scalar>
auto Building20Model<Scalar>::kalman_model(Scalar h) const -> estimate::KalmanModel<Scalar> {
  require_positive("h", h);
  const auto d = discretize::zoh(A(), B(), Bz(), h);
  estimate::KalmanModel<Scalar> km;
  km.Ad = d.Ad;
  km.Bd = d.Bd;
  km.Bzd = d.Bzd;
  km.C = Cy();
  const auto cov = estimate::building_covariances<Scalar>(states(), floors());
  km.G = cov.G;
  km.W = cov.W;
  km.V = cov.V;
  return km;
}

template <typename Scalar>
auto Building20Model<Scalar>::natural_frequencies_hz() const -> Vector {
  validate();
  Eigen::GeneralizedSelfAdjointEigenSolver<Matrix> es(K, M, Eigen::EigenvaluesOnly);
  Vector f = es.eigenvalues().cwiseMax(Scalar(0)).cwiseSqrt() / Scalar(2 * io::kPi);
  return f;
}

template <typename Scalar>
Building20Model<Scalar> model_from_shear_building(const identify::ShearBuildingParameters<Scalar>& p,
                                                  const HydraulicActuatorParameters& actuator, std::string source) {
  const Eigen::Index n = p.stiffness.size();
  if (n < 1) throw DimensionError("parameters.stiffness", "must not be empty");
  require_size("parameters.mass", p.mass, n, 1);
  require_size("parameters.damping", p.damping, n, 1);
  Building20Model<Scalar> m;
  m.M = p.mass.asDiagonal();
  m.K = identify::storey_chain_matrix<Scalar>(p.stiffness);
  m.C = identify::storey_chain_matrix<Scalar>(p.damping);
  m.actuator = actuator;
  m.source = std::move(source);
  m.validate();
  return m;
}

template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, 1> storey_values(const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& A) {
  require_square("A", A);
  const Eigen::Index n = A.rows();
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> p(n);
  for (Eigen::Index j = 1; j < n; ++j) p(j) = -A(j - 1, j);
  // p_1 from the first diagonal entry: A_11 = p_1 + p_2.
  p(0) = n > 1 ? A(0, 0) - p(1) : A(0, 0);
  return p;
}

template <typename Scalar>
simulate::LoopOptions<Scalar> building20_loop_options(const Building20Model<Scalar>& sm, Scalar duration,
                                                      const Building20SensorOptions& s) {
  require_positive("h", s.h);
  require_positive("duration", duration);
  if (!(s.accelerometer_noise_std >= 0) || !(s.ground_noise_std >= 0))
    throw InvalidArgument("sensors", "noise standard deviations must be >= 0");
  simulate::LoopOptions<Scalar> o;
  o.sample_time = Scalar(s.h);
  o.start_time = Scalar(0);
  o.end_time = duration;
  o.sensor_delay = s.one_sample_delay;
  if (s.accelerometer_noise_std > 0)
    o.output_noise_std = simulate::LoopOptions<Scalar>::Vector::Constant(1, Scalar(s.accelerometer_noise_std));
  if (s.ground_noise_std > 0)
    o.disturbance_noise_std = simulate::LoopOptions<Scalar>::Vector::Constant(1, Scalar(s.ground_noise_std));
  o.noise_seed = s.seed;
  o.Q = sm.energy_weight();
  o.R = simulate::LoopOptions<Scalar>::Matrix::Identity(sm.floors(), sm.floors());
  o.divergence_threshold = Scalar(1e9);
  o.progress_label = "building20";
  return o;
}

}  // namespace plants
}  // namespace adastab
