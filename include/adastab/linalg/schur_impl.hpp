#pragma once
// The out-of-class member definitions of RealSchurFactor (linalg/schur.hpp).
#include "adastab/linalg/schur.hpp"

namespace adastab {
namespace linalg {

template <typename Scalar>
void RealSchurFactor<Scalar>::factor(const Eigen::Ref<const Matrix>& A, const char* name) {
  require_finite(name, A);
  require_square(name, A);
  Eigen::RealSchur<Matrix> rs(A.rows());
  rs.compute(A, /*computeU=*/true);
  if (rs.info() != Eigen::Success)
    throw NumericalError(std::string("real Schur factorisation of '") + name +
                         "' did not converge (QR iteration cap reached)");
  U_ = rs.matrixU();
  T_ = rs.matrixT();
  norm_ = T_.norm();  // = ||A||_F, orthogonal invariance
  partition(name);
}

template <typename Scalar>
auto RealSchurFactor<Scalar>::transposed() const -> RealSchurFactor {
  RealSchurFactor r;
  const Eigen::Index n = size();
  r.U_ = U_.rowwise().reverse();
  r.T_ = T_.transpose().reverse();
  r.norm_ = norm_;
  r.eig_ = eig_.reverse();
  r.starts_.resize(starts_.size());
  const std::size_t nb = starts_.size() - 1;
  for (std::size_t k = 0; k <= nb; ++k) r.starts_[k] = n - starts_[nb - k];
  return r;
}

template <typename Scalar>
void RealSchurFactor<Scalar>::partition(const char* name) {
  using std::abs;
  using std::sqrt;
  const Eigen::Index n = T_.rows();
  starts_.clear();
  eig_.resize(n);
  Eigen::Index i = 0;
  while (i < n) {
    starts_.push_back(i);
    if (i + 1 < n && T_(i + 1, i) != Scalar(0)) {
      if (i + 2 < n && T_(i + 2, i + 1) != Scalar(0))
        throw NumericalError(std::string("real Schur form of '") + name +
                             "' is not quasi-triangular (consecutive subdiagonal entries)");
      const Scalar a = T_(i, i), b = T_(i, i + 1), c = T_(i + 1, i), d = T_(i + 1, i + 1);
      const Scalar mid = (a + d) / Scalar(2);
      const Scalar p = (a - d) / Scalar(2);
      const Scalar disc = p * p + b * c;
      if (disc < Scalar(0)) {
        const Scalar im = sqrt(-disc);
        eig_(i) = Complex(mid, im);
        eig_(i + 1) = Complex(mid, -im);
      } else {  // real pair left in a 2x2 block: still solved as a block
        const Scalar s = sqrt(disc);
        eig_(i) = Complex(mid + s, Scalar(0));
        eig_(i + 1) = Complex(mid - s, Scalar(0));
      }
      i += 2;
    } else {
      eig_(i) = Complex(T_(i, i), Scalar(0));
      i += 1;
    }
  }
  starts_.push_back(n);
}

}  // namespace linalg
}  // namespace adastab
