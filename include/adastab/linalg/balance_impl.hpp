#pragma once
// The body of balance_state (linalg/balance.hpp): Osborne's iteration.
#include "adastab/linalg/balance.hpp"

namespace adastab {
namespace linalg {

template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, 1> balance_state(
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& A,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& B,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& C) {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  const Eigen::Index n = A.rows();
  Matrix Ab = A.cwiseAbs();
  Vector brow = B.cols() > 0 ? Vector(B.cwiseAbs().rowwise().sum()) : Vector::Zero(n);
  Vector ccol = C.rows() > 0 ? Vector(C.cwiseAbs().colwise().sum().transpose()) : Vector::Zero(n);
  Vector d = Vector::Ones(n);
  for (int sweep = 0; sweep < 200; ++sweep) {
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Scalar c = Ab.col(i).sum() - Ab(i, i) + ccol(i);
      const Scalar r = Ab.row(i).sum() - Ab(i, i) + brow(i);
      if (!(c > Scalar(0)) || !(r > Scalar(0))) continue;
      const Scalar f = pow2_near(Scalar(std::sqrt(r / c)));
      if (f == Scalar(1)) continue;
      if (c * f + r / f < Scalar(0.95) * (c + r)) {
        Ab.col(i) *= f;
        ccol(i) *= f;
        Ab.row(i) /= f;
        brow(i) /= f;
        d(i) *= f;
        changed = true;
      }
    }
    if (!changed) break;
  }
  return d;
}

}  // namespace linalg
}  // namespace adastab
