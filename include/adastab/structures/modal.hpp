// adastab/structures/modal.hpp -- the lowest natural frequencies and mode
// shapes of a sparse structural model (the RM's Table 5.5 counterpart).
//
// Problem
// -------
//      K phi = lambda M phi,   lambda = omega^2,   f = omega / (2 pi),
//
//  K, M sparse symmetric, K - sigma M positive definite for the shift sigma
//  (sigma = 0: K positive definite, i.e. a restrained structure), M positive
//  semidefinite (massless DOFs allowed: their infinite eigenvalues are never
//  approached from below).
//
// Algorithm
// ---------
//  Subspace iteration with Rayleigh-Ritz projection and shift-invert
//  (K.-J. Bathe, "Finite Element Procedures", Prentice Hall 1996, Sec. 11.6;
//  B.N. Parlett, "The Symmetric Eigenvalue Problem", SIAM 1998, Ch. 14):
//  with A = K - sigma M factorised ONCE by CHOLMOD (Eigen's
//  CholmodSupernodalLLT), and a block X of p > k vectors,
//      1. Xb = A^-1 M X                      (inverse iteration, p solves)
//      2. scale the columns of Xb to unit M-norm (keeps step 3 well scaled)
//      3. Kp = Xb' A Xb = Xb' (M X),  Mp = Xb' M Xb   (p x p projections)
//      4. Kp Q = Mp Q Mu (dense generalized symmetric solve, Eigen), X = Xb Q
//      5. lambda_i = mu_i + sigma; converged when every one of the k lowest
//         changed by at most `tolerance` relative to itself since the last
//         iteration AND every one of the k pairs has a backward error (below)
//         of at most `residual_tolerance` (the vectors converge at the square
//         root of the eigenvalues' rate, so the second test is the binding one).
//  Each Ritz value converges like (lambda_i / lambda_{p+1})^iterations, so p
//  defaults to max(2k, k + 8) (Bathe's choice), capped at n. The start block
//  is the diagonal of M followed by fixed-seed pseudo-random vectors, so the
//  result is reproducible.
//
//  Reported residual of each pair: the normwise backward error
//      eta_i = ||K phi_i - lambda_i M phi_i||_2 / ((||K||_1 + lambda_i ||M||_1) ||phi_i||_2),
//  which is O(machine epsilon) for an accurate pair whatever the spread of the
//  spectrum (the plain ||r|| / ||K phi|| of a low mode of a frame with stiff
//  axial DOFs has a roundoff floor of eps * lambda_max / lambda_i).
//
// Preconditions (checked)
// -----------------------
//  K, M square, same size n >= 1, finite, symmetric (relative tolerance
//  sqrt(eps) in the Frobenius norm); 1 <= k <= n; subspace_size 0 (default)
//  or k <= subspace_size <= n; tolerance > 0; residual_tolerance > 0;
//  max_iterations >= 1.
//
// @throws adastab::DimensionError / InvalidArgument  a precondition above.
// @throws adastab::NumericalError  K - sigma M not positive definite (the
//         factorisation fails), a projected mass matrix that is not positive
//         definite (M X = 0: too many massless DOFs), or no convergence within
//         max_iterations (the error carries the largest backward error and the
//         iteration count).
#pragma once

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>

#include "adastab/core/error.hpp"
#include "adastab/structures/sparse_cholesky.hpp"

namespace adastab {
namespace structures {

struct ModalOptions {
  int subspace_size = 0;        ///< p; 0 = min(n, max(2k, k + 8))
  double shift = 0.0;           ///< sigma; K - sigma M must be positive definite
  double tolerance = 1e-12;     ///< relative eigenvalue change required between iterations
  double residual_tolerance = 1e-12;  ///< backward error required of every pair (see header)
  int max_iterations = 500;     ///< cap; NumericalError when reached
  std::uint32_t seed = 20240;   ///< seed of the pseudo-random start vectors
};

struct ModalResult {
  Eigen::VectorXd eigenvalues;      ///< lambda_i = omega_i^2 [rad^2/s^2], ascending
  Eigen::VectorXd frequencies_hz;   ///< sqrt(lambda_i) / (2 pi)
  Eigen::MatrixXd modes;            ///< n x k, M-orthonormal (phi' M phi = I)
  Eigen::VectorXd residuals;        ///< backward error eta_i of each pair (see header)
  Eigen::VectorXd relative_change;  ///< |lambda_i(last) - lambda_i(previous)| / lambda_i
  int iterations = 0;               ///< subspace iterations performed
  int subspace_size = 0;            ///< p used
};

namespace detail {

inline double sparse_norm1(const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& A) {
  double m = 0.0;
  for (int j = 0; j < A.outerSize(); ++j) {
    double s = 0.0;
    for (Eigen::SparseMatrix<double, Eigen::ColMajor, int>::InnerIterator it(A, j); it; ++it)
      s += std::abs(it.value());
    m = std::max(m, s);
  }
  return m;
}

inline void require_sparse_symmetric(const char* name,
                                     const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& A) {
  if (A.rows() != A.cols()) throw DimensionError(name, "must be square");
  for (Eigen::Index i = 0; i < A.nonZeros(); ++i)
    if (!std::isfinite(A.valuePtr()[i]))
      throw InvalidArgument(name, "must have finite entries (found NaN or Inf)");
  const Eigen::SparseMatrix<double, Eigen::ColMajor, int> At = A.transpose();
  const double scale = A.norm();
  if ((A - At).norm() > std::sqrt(std::numeric_limits<double>::epsilon()) * scale)
    throw InvalidArgument(name, "must be symmetric (||A - A'||_F / ||A||_F exceeds sqrt(eps))");
}

}  // namespace detail

/// The k lowest eigenpairs of K phi = omega^2 M phi (see the header comment).
inline ModalResult lowest_modes(const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& K,
                                const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& M, int k,
                                const ModalOptions& options = {}) {
  using Mat = Eigen::MatrixXd;
  using Vec = Eigen::VectorXd;
  using SpMat = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
  detail::require_sparse_symmetric("K", K);
  detail::require_sparse_symmetric("M", M);
  const Eigen::Index n = K.rows();
  if (n == 0) throw DimensionError("K", "must not be empty");
  if (M.rows() != n) throw DimensionError("M", "must have the size of K");
  if (k < 1 || k > n) throw InvalidArgument("k", "must satisfy 1 <= k <= n");
  int p = options.subspace_size;
  if (p == 0) p = static_cast<int>(std::min<Eigen::Index>(n, std::max(2 * k, k + 8)));
  if (p < k || p > n) throw InvalidArgument("options.subspace_size", "must be 0 or k <= p <= n");
  if (!(options.tolerance > 0.0)) throw InvalidArgument("options.tolerance", "must be > 0");
  if (!(options.residual_tolerance > 0.0))
    throw InvalidArgument("options.residual_tolerance", "must be > 0");
  if (options.max_iterations < 1) throw InvalidArgument("options.max_iterations", "must be >= 1");
  if (!std::isfinite(options.shift)) throw InvalidArgument("options.shift", "must be finite");

  // One factorisation of A = K - sigma M for the whole iteration.
  SpMat A = K;
  if (options.shift != 0.0) A = K - options.shift * M;
  SparseCholesky chol;
  chol.factor(A, "K - shift M");

  // Start block: diag(M), then reproducible pseudo-random vectors.
  Mat X(n, p);
  std::mt19937 gen(options.seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int j = 0; j < p; ++j)
    for (Eigen::Index i = 0; i < n; ++i) X(i, j) = uni(gen);
  X.col(0) = M.diagonal();
  if (X.col(0).norm() == 0.0) X.col(0).setOnes();

  Vec lambda_prev = Vec::Constant(p, std::numeric_limits<double>::quiet_NaN());
  Vec lambda(p), change(k), eta(k);
  const double nK = detail::sparse_norm1(K), nM = detail::sparse_norm1(M);
  Mat Y(n, p), Xb(n, p);
  for (int it = 1; it <= options.max_iterations; ++it) {
    Y.noalias() = M * X;
    Xb = chol.solve(Y);
    if (chol.info() != Eigen::Success) throw NumericalError("modal: CHOLMOD solve failed", -1.0, it);
    // unit M-norm columns; Y is rescaled with them so that A Xb = Y still holds
    Mat MXb = M * Xb;
    for (int j = 0; j < p; ++j) {
      const double mn2 = Xb.col(j).dot(MXb.col(j));
      if (!(mn2 > 0.0))
        throw NumericalError("modal: an iteration vector has zero M-norm (M X = 0: massless model?)",
                             -1.0, it);
      const double s = 1.0 / std::sqrt(mn2);
      Xb.col(j) *= s;
      MXb.col(j) *= s;
      Y.col(j) *= s;
    }
    Mat Kp = Xb.transpose() * Y;
    Mat Mp = Xb.transpose() * MXb;
    Kp = (0.5 * (Kp + Kp.transpose())).eval();
    Mp = (0.5 * (Mp + Mp.transpose())).eval();
    Eigen::GeneralizedSelfAdjointEigenSolver<Mat> ges(Kp, Mp, Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
    if (ges.info() != Eigen::Success)
      throw NumericalError("modal: projected mass matrix not positive definite (dependent iteration vectors)",
                           -1.0, it);
    X.noalias() = Xb * ges.eigenvectors();
    lambda = ges.eigenvalues().array() + options.shift;

    bool converged = it > 1;
    for (int i = 0; i < k; ++i) {
      change(i) = std::abs(lambda(i) - lambda_prev(i)) / std::abs(lambda(i));
      if (!(change(i) <= options.tolerance)) converged = false;
    }
    lambda_prev = lambda;
    if (converged || it == options.max_iterations) {
      // backward errors of the k pairs (p - k further columns are not reported)
      for (int i = 0; i < k; ++i) {
        const Vec phi = X.col(i);
        const Vec res = K * phi - lambda(i) * (M * phi);
        eta(i) = res.norm() / ((nK + std::abs(lambda(i)) * nM) * phi.norm());
        if (!(eta(i) <= options.residual_tolerance)) converged = false;
      }
    }
    if (converged || it == options.max_iterations) {
      ModalResult r;
      r.eigenvalues = lambda.head(k);
      r.frequencies_hz = r.eigenvalues.array().max(0.0).sqrt() / (2.0 * 3.14159265358979323846);
      r.modes = X.leftCols(k);
      r.residuals = eta;
      r.relative_change = change;
      r.iterations = it;
      r.subspace_size = p;
      if (!converged) {
        std::ostringstream m;
        m << "modal: subspace iteration did not converge in " << options.max_iterations
          << " iterations (largest relative eigenvalue change " << change.maxCoeff() << ", tolerance "
          << options.tolerance << "; largest backward error " << eta.maxCoeff() << ", tolerance "
          << options.residual_tolerance << ")";
        throw NumericalError(m.str(), eta.maxCoeff(), it);
      }
      return r;
    }
  }
  throw NumericalError("modal: unreachable", -1.0, options.max_iterations);  // loop always returns
}

}  // namespace structures
}  // namespace adastab
