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

/// max_j sum_i |A_ij| (the 1-norm).
double sparse_norm1(const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& A);

/// Checks A square, finite and symmetric (relative tolerance sqrt(eps) in
/// the Frobenius norm). @throws DimensionError, InvalidArgument naming `name`.
void require_sparse_symmetric(const char* name, const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& A);

}  // namespace detail

/// The k lowest eigenpairs of K phi = omega^2 M phi (see the header comment).
ModalResult lowest_modes(const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& K,
                         const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& M, int k,
                         const ModalOptions& options = {});

}  // namespace structures
}  // namespace adastab
