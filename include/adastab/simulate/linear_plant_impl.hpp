#pragma once
// The bodies of LinearPlant (linear_plant.hpp): the exact one-sample map and
// its Van Loan cost integral.
#include <algorithm>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>
#include <utility>

#include "adastab/simulate/linear_plant.hpp"

namespace adastab {
namespace simulate {

template <typename Scalar>
LinearPlant<Scalar>::LinearPlant(const Matrix& A, const Matrix& B) : LinearPlant(A, B, Matrix::Zero(A.rows(), 0)) {}

template <typename Scalar>
LinearPlant<Scalar>::LinearPlant(const Matrix& A, const Matrix& B, const Matrix& Bz)
    : LinearPlant(A, B, Bz, Matrix::Identity(A.rows(), A.rows()), Matrix::Zero(A.rows(), B.cols()),
                  Matrix::Zero(A.rows(), Bz.cols())) {}

template <typename Scalar>
LinearPlant<Scalar>::LinearPlant(const Matrix& A, const Matrix& B, const Matrix& Bz, const Matrix& C,
                                 const Matrix& D, const Matrix& Dz)
    : Base(checked_rows(A), B.cols(), Bz.cols(), C.rows()) {
  check_all(A, B, Bz, C, D, Dz);
  A_ = A, B_ = B, Bz_ = Bz, C_ = C, D_ = D, Dz_ = Dz;
  const Eigen::Index p = xi_size();
  xi_ = Vector::Zero(p);
  Wxi_ = Vector::Zero(p);
  x_next_ = Vector::Zero(this->state_size());
  cache_.reserve(kCacheSize);
}

template <typename Scalar>
const char* LinearPlant<Scalar>::name() const noexcept {
  return "LinearPlant";
}

template <typename Scalar>
bool LinearPlant<Scalar>::is_linear() const noexcept {
  return true;
}

template <typename Scalar>
void LinearPlant<Scalar>::set_matrices(const Matrix& A, const Matrix& B, const Matrix& Bz, const Matrix& C,
                                       const Matrix& D, const Matrix& Dz) {
  check_all(A, B, Bz, C, D, Dz);
  if (A.rows() != this->state_size() || B.cols() != this->input_size() ||
      Bz.cols() != this->disturbance_size() || C.rows() != this->output_size())
    throw DimensionError("A", "set_matrices must keep the plant's dimensions (n, m, n_z, n_y)");
  A_ = A, B_ = B, Bz_ = Bz, C_ = C, D_ = D, Dz_ = Dz;
  cache_.clear();
}

template <typename Scalar>
void LinearPlant<Scalar>::set_matrices(const Matrix& A, const Matrix& B, const Matrix& Bz) {
  set_matrices(A, B, Bz, C_, D_, Dz_);
}

template <typename Scalar>
void LinearPlant<Scalar>::set_A(const Matrix& A) {
  set_matrices(A, B_, Bz_, C_, D_, Dz_);
}

template <typename Scalar>
auto LinearPlant<Scalar>::discretization(Scalar h) -> const Discretization& {
  require_positive("h", h);
  return lookup(h);
}

template <typename Scalar>
void LinearPlant<Scalar>::prepare(Scalar h) {
  (void)discretization(h);
}

template <typename Scalar>
void LinearPlant<Scalar>::derivative(Scalar, const ConstRef& x, const ConstRef& u, const ConstRef& z,
                                     Eigen::Ref<Vector> dx) const {
  dx.noalias() = A_ * x;
  if (B_.cols() > 0) dx.noalias() += B_ * u;
  if (Bz_.cols() > 0) dx.noalias() += Bz_ * z;
}

template <typename Scalar>
Scalar LinearPlant<Scalar>::do_advance(Scalar, Scalar h, const ConstRef& u, const ConstRef& z0,
                                       const ConstRef& z1, Eigen::Ref<Vector> x) {
  const Discretization& d = lookup(h);
  const Eigen::Index n = this->state_size(), m = this->input_size(), nz = this->disturbance_size();
  xi_.head(n) = x;
  xi_.segment(n, m) = u;
  xi_.segment(n + m, nz) = z0;
  xi_.tail(nz) = (z1 - z0) / h;
  x_next_.noalias() = d.Phi * xi_;
  Scalar cost = Scalar(0);
  if (d.has_cost) {
    Wxi_.noalias() = d.W.template selfadjointView<Eigen::Lower>() * xi_;
    // W is PSD: a negative value is roundoff of a (near) zero integral.
    cost = std::max(Scalar(0), xi_.dot(Wxi_));
  }
  x = x_next_;
  return cost;
}

template <typename Scalar>
void LinearPlant<Scalar>::do_output(Scalar, const ConstRef& x, const ConstRef& u, const ConstRef& z,
                                    Eigen::Ref<Vector> y) const {
  if (y.size() == 0) return;
  y.noalias() = C_ * x;
  if (D_.cols() > 0) y.noalias() += D_ * u;
  if (Dz_.cols() > 0) y.noalias() += Dz_ * z;
}

template <typename Scalar>
void LinearPlant<Scalar>::on_cost_weights_changed() {
  cache_.clear();
}

template <typename Scalar>
Eigen::Index LinearPlant<Scalar>::checked_rows(const Matrix& A) {
  require_square("A", A);
  return A.rows();
}

template <typename Scalar>
void LinearPlant<Scalar>::check_all(const Matrix& A, const Matrix& B, const Matrix& Bz, const Matrix& C,
                                    const Matrix& D, const Matrix& Dz) {
  require_square("A", A);
  const Eigen::Index n = A.rows(), m = B.cols(), nz = Bz.cols(), ny = C.rows();
  require_size("B", B, n, m);
  require_size("Bz", Bz, n, nz);
  require_size("C", C, ny, n);
  require_size("D", D, ny, m);
  require_size("Dz", Dz, ny, nz);
  require_finite("A", A);
  require_finite("B", B);
  require_finite("Bz", Bz);
  require_finite("C", C);
  require_finite("D", D);
  require_finite("Dz", Dz);
}

template <typename Scalar>
Eigen::Index LinearPlant<Scalar>::xi_size() const {
  return this->state_size() + this->input_size() + 2 * this->disturbance_size();
}

template <typename Scalar>
Scalar LinearPlant<Scalar>::l1_norm(const Matrix& M) {
  return M.size() == 0 ? Scalar(0) : M.cwiseAbs().colwise().sum().maxCoeff();
}

template <typename Scalar>
Scalar LinearPlant<Scalar>::pow2_downscale(Scalar value, Scalar target) {
  if (!(value > target) || !(target > Scalar(0))) return Scalar(1);
  const int e = static_cast<int>(std::ceil(std::log2(static_cast<double>(value / target))));
  return std::ldexp(Scalar(1), -e);
}

template <typename Scalar>
auto LinearPlant<Scalar>::lookup(Scalar h) -> const Discretization& {
  for (const Discretization& d : cache_)
    if (d.h == h) return d;
  Discretization d = compute(h);
  if (cache_.size() < kCacheSize) {
    cache_.push_back(std::move(d));
    return cache_.back();
  }
  Discretization& slot = cache_[next_slot_];
  next_slot_ = (next_slot_ + 1) % kCacheSize;
  slot = std::move(d);
  return slot;
}

template <typename Scalar>
auto LinearPlant<Scalar>::compute(Scalar h) const -> Discretization {
  const Eigen::Index n = this->state_size(), m = this->input_size(), nz = this->disturbance_size();
  const Eigen::Index p = xi_size();
  const Matrix& Q = this->cost_Q();

  // Balance: xi = Dg xi_s, Dg = diag(I, sb I, sz I, sz I), F_s = Dg^-1 F Dg.
  const Scalar normA = l1_norm(A_);
  const Scalar target = normA > Scalar(0) ? normA : Scalar(1) / h;
  const Scalar sb = pow2_downscale(l1_norm(B_), target);
  const Scalar sz = pow2_downscale(l1_norm(Bz_), target);
  Matrix F = Matrix::Zero(p, p);
  F.topLeftCorner(n, n) = A_;
  F.block(0, n, n, m) = sb * B_;
  F.block(0, n + m, n, nz) = sz * Bz_;
  F.block(n + m, n + m + nz, nz, nz).setIdentity();

  Vector dg(p);
  dg.head(n).setOnes();
  dg.segment(n, m).setConstant(sb);
  dg.tail(2 * nz).setConstant(sz);

  Discretization d;
  d.h = h;
  const Matrix hF = h * F;
  const Matrix E = hF.exp();
  // Phi_x = first block row of Dg E Dg^-1 (the x rows of Dg are 1).
  d.Phi = E.topRows(n) * dg.cwiseInverse().asDiagonal();

  d.has_cost = Q.size() > 0 && Q.cwiseAbs().maxCoeff() > Scalar(0);
  if (d.has_cost) {
    const Scalar normF = l1_norm(F);
    const Scalar sq = pow2_downscale(l1_norm(Q), normF > Scalar(0) ? normF : Scalar(1) / h);
    // tau = h / 2^s with ||F tau||_1 <= 1/2.
    int s = 0;
    while (s < 200 && normF * std::ldexp(h, -s) > Scalar(0.5)) ++s;
    const Scalar tau = std::ldexp(h, -s);
    Matrix M = Matrix::Zero(2 * p, 2 * p);
    M.topLeftCorner(p, p) = -tau * F.transpose();
    M.block(0, p, n, n) = (tau * sq) * Q;
    M.bottomRightCorner(p, p) = tau * F;
    const Matrix G = M.exp();
    Matrix Phi = G.bottomRightCorner(p, p);
    Matrix W = Phi.transpose() * G.topRightCorner(p, p);
    W = ((W + W.transpose()) / Scalar(2)).eval();
    for (int k = 0; k < s; ++k) {
      W += Phi.transpose() * W * Phi;
      W = ((W + W.transpose()) / Scalar(2)).eval();
      Phi = (Phi * Phi).eval();
    }
    // Unscale: W = Dg^-1 W_s Dg^-1 / sq.
    const Vector di = dg.cwiseInverse();
    d.W = di.asDiagonal() * W * di.asDiagonal();
    d.W /= sq;
  } else {
    d.W = Matrix::Zero(p, p);
  }
  return d;
}

}  // namespace simulate
}  // namespace adastab
