#pragma once
// adastab/discretize/zoh_impl.hpp -- the bodies of zoh() and zoh_cost() (see zoh.hpp).

#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/discretize/zoh.hpp"
#include "adastab/linalg/balance.hpp"

namespace adastab {
namespace discretize {
namespace detail {

template <typename DerivedA>
void check_state_matrix(const Eigen::MatrixBase<DerivedA>& A) {
  require_square("A", A);
  require_finite("A", A);
}

template <typename DerivedX>
void check_input_matrix(const char* name, const Eigen::MatrixBase<DerivedX>& X, Eigen::Index n) {
  if (X.rows() != n)
    throw DimensionError(name, "must have " + std::to_string(n) + " rows (A is " +
                                   ::adastab::detail::dims(n, n) + ", " + name + " is " +
                                   ::adastab::detail::dims(X.rows(), X.cols()) + ")");
  require_finite(name, X);
}

/// Core of zoh(): one block exponential for the stacked inputs [B, Bz].
template <typename Scalar>
void zoh_impl(const DynMatrix<Scalar>& A, const DynMatrix<Scalar>& inputs, Scalar h,
              DynMatrix<Scalar>& Ad, DynMatrix<Scalar>& Gd) {
  const Eigen::Index n = A.rows();
  const Eigen::Index m = inputs.cols();
  // 1. State balancing, x = D x_b (exact powers of two, see the header).
  const Eigen::Matrix<Scalar, Eigen::Dynamic, 1> d =
      linalg::balance_state<Scalar>(A, inputs, DynMatrix<Scalar>::Zero(0, n));
  const DynMatrix<Scalar> Ab = d.cwiseInverse().asDiagonal() * A * d.asDiagonal();
  const DynMatrix<Scalar> Gb = d.cwiseInverse().asDiagonal() * inputs;
  // 2. Scale the input block so that its 1-norm does not exceed that of A (or
  // 1/h when A = 0): avoids overscaling in the Pade squaring count.
  const Scalar normA = l1_norm(Ab);
  const Scalar target = normA > Scalar(0) ? normA : Scalar(1) / h;
  const Scalar s = pow2_downscale(l1_norm(Gb), target);

  DynMatrix<Scalar> M = DynMatrix<Scalar>::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = h * Ab;
  M.topRightCorner(n, m) = (h * s) * Gb;
  const DynMatrix<Scalar> E = M.exp();
  Ad = d.asDiagonal() * E.topLeftCorner(n, n) * d.cwiseInverse().asDiagonal();
  Gd = d.asDiagonal() * E.topRightCorner(n, m) / s;
}

template <typename Scalar>
ZohResult<Scalar> zoh(const Eigen::Ref<const DynMatrix<Scalar>>& A,
                      const Eigen::Ref<const DynMatrix<Scalar>>& B, Scalar h) {
  require_positive("h", h);
  check_state_matrix(A);
  check_input_matrix("B", B, A.rows());

  ZohResult<Scalar> r;
  zoh_impl<Scalar>(A, B, h, r.Ad, r.Bd);
  r.Bzd.resize(A.rows(), 0);
  return r;
}

template <typename Scalar>
ZohResult<Scalar> zoh(const Eigen::Ref<const DynMatrix<Scalar>>& A,
                      const Eigen::Ref<const DynMatrix<Scalar>>& B,
                      const Eigen::Ref<const DynMatrix<Scalar>>& Bz, Scalar h) {
  using Matrix = DynMatrix<Scalar>;
  require_positive("h", h);
  check_state_matrix(A);
  check_input_matrix("B", B, A.rows());
  check_input_matrix("Bz", Bz, A.rows());

  const Eigen::Index n = A.rows(), m = B.cols(), mz = Bz.cols();
  // Balance B and Bz separately (their units may differ by orders of magnitude).
  const Matrix Bm = B, Bzm = Bz, Am = A;
  const Scalar normA = l1_norm(Am);
  const Scalar target = normA > Scalar(0) ? normA : Scalar(1) / h;
  const Scalar sb = pow2_downscale(l1_norm(Bm), target);
  const Scalar sz = pow2_downscale(l1_norm(Bzm), target);
  Matrix inputs(n, m + mz);
  inputs << sb * Bm, sz * Bzm;

  ZohResult<Scalar> r;
  Matrix Gd;
  zoh_impl<Scalar>(Am, inputs, h, r.Ad, Gd);
  r.Bd = Gd.leftCols(m) / sb;
  r.Bzd = Gd.rightCols(mz) / sz;
  return r;
}

template <typename Scalar>
ZohCostResult<Scalar> zoh_cost(const Eigen::Ref<const DynMatrix<Scalar>>& A,
                               const Eigen::Ref<const DynMatrix<Scalar>>& B,
                               const Eigen::Ref<const DynMatrix<Scalar>>& Q,
                               const Eigen::Ref<const DynMatrix<Scalar>>& R,
                               const Eigen::Ref<const DynMatrix<Scalar>>& N, Scalar h) {
  using Matrix = DynMatrix<Scalar>;
  require_positive("h", h);
  check_state_matrix(A);
  check_input_matrix("B", B, A.rows());
  const Eigen::Index n = A.rows(), m = B.cols(), p = n + m;
  require_size("Q", Q, n, n);
  require_finite("Q", Q);
  require_symmetric("Q", Q);
  require_size("R", R, m, m);
  require_finite("R", R);
  require_symmetric("R", R);
  require_size("N", N, n, m);
  require_finite("N", N);

  // 1. State balancing, x = D x_b (see the header): A_b = D^-1 A D,
  // B_b = D^-1 B, Q_b = D Q D, N_b = D N; undone exactly at the end.
  const Matrix Q0 = Q, N0 = N;
  const Eigen::Matrix<Scalar, Eigen::Dynamic, 1> d = linalg::balance_state<Scalar>(Matrix(A), Matrix(B), Q0);
  const auto Di = d.cwiseInverse().asDiagonal();
  const Matrix Am = Di * A * d.asDiagonal(), Bm = Di * B;
  const Matrix Qb = d.asDiagonal() * Q0 * d.asDiagonal(), Nb = d.asDiagonal() * N0;
  // 2. Balancing by exact powers of two (see header): input columns scaled by sb
  // (F_s = D^-1 F D, D = diag(I, sb I), W_s = D W D), then the weight by sw
  // (G12 scales linearly with W). Wd = D^-1 (Wd_s / sw) D^-1.
  const Scalar normA = l1_norm(Am);
  const Scalar target = normA > Scalar(0) ? normA : Scalar(1) / h;
  const Scalar sb = pow2_downscale(l1_norm(Bm), target);

  Matrix F = Matrix::Zero(p, p);
  F.topLeftCorner(n, n) = Am;
  F.topRightCorner(n, m) = sb * Bm;
  Matrix W(p, p);
  W.topLeftCorner(n, n) = (Qb + Qb.transpose()) / Scalar(2);
  W.topRightCorner(n, m) = sb * Nb;
  W.bottomLeftCorner(m, n) = sb * Nb.transpose();
  W.bottomRightCorner(m, m) = (sb * sb) * (R + R.transpose()) / Scalar(2);
  const Scalar normF = l1_norm(F);
  const Scalar sw = pow2_downscale(l1_norm(W), normF > Scalar(0) ? normF : Scalar(1) / h);
  W *= sw;

  Matrix M = Matrix::Zero(2 * p, 2 * p);
  M.topLeftCorner(p, p) = -h * F.transpose();
  M.topRightCorner(p, p) = h * W;
  M.bottomRightCorner(p, p) = h * F;
  const Matrix E = M.exp();
  const Matrix G22 = E.bottomRightCorner(p, p);
  const Matrix G12 = E.topRightCorner(p, p);
  Matrix Wd = G22.transpose() * G12;
  Wd = (Wd + Wd.transpose()).eval() / (Scalar(2) * sw);

  ZohCostResult<Scalar> r;
  r.Ad = d.asDiagonal() * G22.topLeftCorner(n, n) * Di;
  r.Bd = d.asDiagonal() * G22.topRightCorner(n, m) / sb;
  r.Qd = Di * Wd.topLeftCorner(n, n) * Di;
  r.Nd = Di * Wd.topRightCorner(n, m) / sb;
  r.Rd = Wd.bottomRightCorner(m, m) / (sb * sb);
  return r;
}

template <typename Scalar>
ZohCostResult<Scalar> zoh_cost(const Eigen::Ref<const DynMatrix<Scalar>>& A,
                               const Eigen::Ref<const DynMatrix<Scalar>>& B,
                               const Eigen::Ref<const DynMatrix<Scalar>>& Q,
                               const Eigen::Ref<const DynMatrix<Scalar>>& R, Scalar h) {
  const DynMatrix<Scalar> N = DynMatrix<Scalar>::Zero(A.rows(), B.cols());
  return zoh_cost<Scalar>(A, B, Q, R, N, h);
}

}  // namespace detail
}  // namespace discretize
}  // namespace adastab
