// adastab/linalg/balance.hpp -- diagonal state balancing by exact powers of two.
//
// Computes d such that, with D = diag(d),
//     A_bal = D^-1 A D,   B_bal = D^-1 B,   C_bal = C D
// has, for every state i, off-diagonal row and column 1-norms (row i of
// A_bal plus row i of B_bal; column i of A_bal plus column i of C_bal) equal
// within a factor of 2.
//
// Why: a model in mixed units (the building of thesis Sec. 5.2 with
// actuator forces in N beside displacements in m: entries of A from 1 to
// 5.8e9) has a huge norm although its dynamics are moderate. Algorithms whose
// accuracy is relative to ||A|| (the scaling-and-squaring matrix exponential
// behind zoh, Eq. (3.22); Hamiltonian eigenvalue methods) then lose the small
// entries. Balancing is a similarity transformation, so it changes no
// eigenvalue or transfer function, and with powers of two D^-1 A D is exact
// in floating point: undoing it afterwards adds no rounding error.
//
// Algorithm: Osborne's iteration as in LAPACK xGEBAL (job 'S', no
// permutations; Parlett and Reinsch, Numer. Math. 13:293-304, 1969), extended
// by the rows of B and the columns of C as in SLICOT TB01ID / MATLAB ssbal.
// A scaling is accepted only if it reduces c + r by 5 % (xGEBAL's 0.95
// factor), so the iteration terminates; it is capped at 200 sweeps (each
// accepted step reduces the sum of norms geometrically, the cap is a guard).
// Factors are limited to 2^+-60 per state.
//
// Preconditions: A square; B with A.rows() rows, C with A.cols() columns
// (either may have zero columns / rows). Not checked here (callers validate
// their arguments first); entries are assumed finite.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace adastab {
namespace linalg {

/// 2^round(log2(ratio)), clamped to 2^+-60; 1 for a non-positive or
/// non-finite ratio.
template <typename Scalar>
Scalar pow2_near(Scalar ratio) {
  if (!(ratio > Scalar(0)) || !std::isfinite(static_cast<double>(ratio))) return Scalar(1);
  const int e = static_cast<int>(std::lround(std::log2(static_cast<double>(ratio))));
  return std::ldexp(Scalar(1), std::max(-60, std::min(60, e)));
}

/// The balancing scales d of (A, B, C) (see the header comment): A_bal =
/// D^-1 A D, B_bal = D^-1 B, C_bal = C D, D = diag(d), every d_i a power of 2.
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, 1> balance_state(
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& A,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& B,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& C);

}  // namespace linalg
}  // namespace adastab

#include "adastab/linalg/balance_impl.hpp"  // bodies: other Scalar types instantiate implicitly
namespace adastab {
namespace linalg {
extern template Eigen::VectorXd balance_state<double>(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                                      const Eigen::MatrixXd& C);
}  // namespace linalg
}  // namespace adastab
