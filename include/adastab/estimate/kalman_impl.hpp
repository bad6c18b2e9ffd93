#pragma once
// adastab/estimate/kalman_impl.hpp -- the bodies of the steady-state Kalman filter and of the
// covariance / model factories (Eqs. (5.23)-(5.25), (5.45)-(5.48); see kalman.hpp).

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/estimate/kalman.hpp"
#include "adastab/linalg/checks.hpp"
#include "adastab/linalg/riccati.hpp"

namespace adastab {
namespace estimate {

// ---- factories ---------------------------------------------------------------------

namespace detail {

template <typename Scalar>
NoiseCovariances<Scalar> drill_string_covariances(
    const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& Bzd, Eigen::Index ny) {
  using Matrix = typename NoiseCovariances<Scalar>::Matrix;
  if (ny < 1) throw DimensionError("ny", "must be >= 1");
  NoiseCovariances<Scalar> c;
  c.G = Bzd;
  c.W = Matrix::Identity(Bzd.cols(), Bzd.cols());
  c.V = Scalar(5.5) * Matrix::Identity(ny, ny);
  return c;
}

template <typename Scalar>
KalmanModel<Scalar> full_state_model(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& Ad,
                                     const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& Bd,
                                     const NoiseCovariances<Scalar>& noise) {
  using Matrix = typename KalmanModel<Scalar>::Matrix;
  KalmanModel<Scalar> m;
  m.Ad = Ad;
  m.Bd = Bd;
  m.C = Matrix::Identity(Ad.rows(), Ad.cols());
  m.G = noise.G;
  m.W = noise.W;
  m.V = noise.V;
  return m;
}

}  // namespace detail

template <typename Scalar>
NoiseCovariances<Scalar> building_covariances(Eigen::Index n, Eigen::Index ny) {
  using Matrix = typename NoiseCovariances<Scalar>::Matrix;
  if (n < 1) throw DimensionError("n", "must be >= 1");
  if (ny < 1) throw DimensionError("ny", "must be >= 1");
  NoiseCovariances<Scalar> c;
  c.G = Matrix::Identity(n, n);
  c.W = Scalar(1e-6) * Matrix::Identity(n, n);
  c.V = Matrix::Identity(ny, ny);
  return c;
}

// ---- SteadyStateKalman -------------------------------------------------------------

template <typename Scalar>
SteadyStateKalman<Scalar>::SteadyStateKalman(const Model& model, const Options& options)
    : model_(normalised(model)), options_(options) {
  design();
  filtered_ = Vector::Zero(n_);
  predicted_ = Vector::Zero(n_);
  innovation_ = Vector::Zero(ny_);
}

template <typename Scalar>
void SteadyStateKalman<Scalar>::reset(const VectorRef& x0) {
  require_size("x0", x0, n_, 1);
  require_finite("x0", x0);
  predicted_ = x0;
  filtered_ = x0;
  innovation_.setZero();
  used_ = false;
}

template <typename Scalar>
void SteadyStateKalman<Scalar>::reset() {
  predicted_.setZero();
  filtered_.setZero();
  innovation_.setZero();
  used_ = false;
}

template <typename Scalar>
auto SteadyStateKalman<Scalar>::correct(const VectorRef& y, const VectorRef& u, const VectorRef& z) -> const Vector& {
  check_inputs(u, z);
  require_size("y", y, ny_, 1);
  filtered_ = predicted_;
  if (!y.allFinite()) {
    used_ = false;
    innovation_.setZero();
    return filtered_;
  }
  innovation_ = y;
  innovation_.noalias() -= model_.C * predicted_;
  if (has_D_) innovation_.noalias() -= model_.D * u;
  if (has_Dz_) innovation_.noalias() -= model_.Dz * z;
  filtered_.noalias() += M_ * innovation_;
  used_ = true;
  return filtered_;
}

template <typename Scalar>
auto SteadyStateKalman<Scalar>::skip_measurement() -> const Vector& {
  filtered_ = predicted_;
  innovation_.setZero();
  used_ = false;
  return filtered_;
}

template <typename Scalar>
auto SteadyStateKalman<Scalar>::predict(const VectorRef& u, const VectorRef& z) -> const Vector& {
  check_inputs(u, z);
  predicted_.noalias() = model_.Ad * filtered_;
  if (m_ > 0) predicted_.noalias() += model_.Bd * u;
  if (nz_ > 0) predicted_.noalias() += model_.Bzd * z;
  return predicted_;
}

template <typename Scalar>
auto SteadyStateKalman<Scalar>::update(const VectorRef& y, const VectorRef& u, const VectorRef& z) -> const Vector& {
  correct(y, u, z);
  predict(u, z);
  return current_estimate();
}

template <typename Scalar>
auto SteadyStateKalman<Scalar>::initialize_from_measurement(const VectorRef& y, const VectorRef& u,
                                                            const VectorRef& z) -> const Vector& {
  check_inputs(u, z);
  require_size("y", y, ny_, 1);
  if (!y.allFinite()) return skip_measurement();
  innovation_ = y;
  if (has_D_) innovation_.noalias() -= model_.D * u;
  if (has_Dz_) innovation_.noalias() -= model_.Dz * z;
  filtered_.noalias() = C_pinv_ * innovation_;
  innovation_.setZero();
  used_ = true;
  return filtered_;
}

template <typename Scalar>
auto SteadyStateKalman<Scalar>::normalised(const Model& in) -> Model {
  Model m = in;
  require_square("model.Ad", m.Ad);
  const Eigen::Index n = m.Ad.rows();
  if (m.Bd.size() == 0) m.Bd.resize(n, 0);
  if (m.Bzd.size() == 0) m.Bzd.resize(n, 0);
  if (m.Bd.rows() != n)
    throw DimensionError("model.Bd", "must have " + std::to_string(n) + " rows (is " +
                                         adastab::detail::dims(m.Bd.rows(), m.Bd.cols()) + ")");
  if (m.Bzd.rows() != n)
    throw DimensionError("model.Bzd", "must have " + std::to_string(n) + " rows (is " +
                                          adastab::detail::dims(m.Bzd.rows(), m.Bzd.cols()) + ")");
  if (m.C.cols() != n || m.C.rows() < 1)
    throw DimensionError("model.C", "must be ny x " + std::to_string(n) + " with ny >= 1 (is " +
                                        adastab::detail::dims(m.C.rows(), m.C.cols()) + ")");
  const Eigen::Index ny = m.C.rows(), mu = m.Bd.cols(), nz = m.Bzd.cols();
  if (m.D.size() == 0) m.D = Matrix::Zero(ny, mu);
  if (m.Dz.size() == 0) m.Dz = Matrix::Zero(ny, nz);
  if (m.G.size() == 0) m.G = Matrix::Identity(n, n);
  require_size("model.D", m.D, ny, mu);
  require_size("model.Dz", m.Dz, ny, nz);
  if (m.G.rows() != n || m.G.cols() < 1)
    throw DimensionError("model.G", "must have " + std::to_string(n) + " rows and >= 1 column (is " +
                                        adastab::detail::dims(m.G.rows(), m.G.cols()) + ")");
  require_size("model.W", m.W, m.G.cols(), m.G.cols());
  require_size("model.V", m.V, ny, ny);
  require_finite("model.Ad", m.Ad);
  require_finite("model.Bd", m.Bd);
  require_finite("model.Bzd", m.Bzd);
  require_finite("model.C", m.C);
  require_finite("model.D", m.D);
  require_finite("model.Dz", m.Dz);
  require_finite("model.G", m.G);
  require_finite("model.W", m.W);
  require_finite("model.V", m.V);
  require_positive_semidefinite("model.W", m.W);
  require_positive_definite("model.V", m.V);
  return m;
}

template <typename Scalar>
void SteadyStateKalman<Scalar>::design() {
  if (options_.riccati.N.size() != 0) throw InvalidArgument("options.riccati.N", "must be empty");
  if (options_.riccati.alpha != Scalar(1)) throw InvalidArgument("options.riccati.alpha", "must be 1");
  const Model& m = model_;
  n_ = m.Ad.rows();
  m_ = m.Bd.cols();
  nz_ = m.Bzd.cols();
  ny_ = m.C.rows();
  has_D_ = m_ > 0 && m.D.cwiseAbs().maxCoeff() > Scalar(0);
  has_Dz_ = nz_ > 0 && m.Dz.cwiseAbs().maxCoeff() > Scalar(0);
  Matrix GWG = m.G * m.W * m.G.transpose();
  GWG = (GWG + GWG.transpose()).eval() / Scalar(2);
  // Dual DARE: (Ad', C') stabilisable <=> (Ad, C) detectable; (Ad', (GWG')^1/2)
  // detectable <=> (Ad, G W^1/2) stabilisable. Renamed to the filter's terms.
  const Matrix At = m.Ad.transpose(), Ct = m.C.transpose();
  try {
    riccati_ = linalg::solve_dare(At, Ct, GWG, m.V, options_.riccati);
  } catch (const NotWellPosedError& e) {
    if (e.argument() == "(A, B)")
      throw NotWellPosedError("(Ad, C)", std::string("must be detectable (a mode with |lambda| >= 1 is "
                                                     "unobservable within tolerance) [") + e.what() + "]");
    if (e.argument() == "(A, Q)")
      throw NotWellPosedError("(Ad, G W G')",
                              std::string("must be stabilisable (every mode with |lambda| >= 1 must be "
                                          "driven by the process noise G w) [") + e.what() + "]");
    throw;
  }
  const Matrix& S = riccati_.P;
  Matrix Sy = m.V;
  Sy.noalias() += m.C * S * m.C.transpose();
  Eigen::LLT<Matrix> llt(Sy);
  if (llt.info() != Eigen::Success)
    throw NumericalError("SteadyStateKalman: V + C Sigma C' is not numerically positive definite");
  M_ = llt.solve(m.C * S).transpose();  // Sigma C' Sy^-1 (Sy, Sigma symmetric)
  L_.noalias() = m.Ad * M_;
  Matrix ImMC = Matrix::Identity(n_, n_);
  ImMC.noalias() -= M_ * m.C;
  Sigma_f_ = ImMC * S * ImMC.transpose();
  Sigma_f_.noalias() += M_ * m.V * M_.transpose();
  Sigma_f_ = (Sigma_f_ + Sigma_f_.transpose()).eval() / Scalar(2);
  Matrix Ae = m.Ad;
  Ae.noalias() -= L_ * m.C;
  rho_ = linalg::spectral_radius(Ae);
  // Minimum-norm least-squares inverse of C for initialize_from_measurement().
  Eigen::CompleteOrthogonalDecomposition<Matrix> cod(m.C);
  C_pinv_ = cod.pseudoInverse();
}

template <typename Scalar>
void SteadyStateKalman<Scalar>::check_inputs(const VectorRef& u, const VectorRef& z) const {
  require_size("u", u, m_, 1);
  require_size("z", z, nz_, 1);
  if (!u.allFinite()) throw InvalidArgument("u", "must be finite (a known input)");
  if (!z.allFinite()) throw InvalidArgument("z", "must be finite (a measured known input)");
}

}  // namespace estimate
}  // namespace adastab
