// adastab/structures/sparse_cholesky.hpp -- CHOLMOD Cholesky LL' (Eigen's
// CholmodSupport, Eigen::CholmodDecomposition) with an allocation-free
// repeated solve.
//
// CHOLMOD is private to the library (component adastab::sparse): the factor
// and CHOLMOD's common live behind a pImpl, so this header includes no
// SuiteSparse header. solve() and info() are what the class used to inherit
// from Eigen::CholmodDecomposition (a dense right-hand side, any number of
// columns, through cholmod_solve).
//
// Method: simplicial LL' by default. A plane frame's factor is very sparse
// (the 20-storey RM: n = 2553, about 16 000 entries in L), and its supernodes
// are tiny, so the supernodal solve spends its time in BLAS call overhead:
// measured on the RM, one solve takes 39 us simplicial vs 123 us supernodal
// (CPU time, reference BLAS). Method::Supernodal is there for denser models.
//
// Eigen's solve() goes through cholmod_solve, which
// allocates the result (and its workspace) on every call. Time stepping solves
// with the same factor thousands of times, so this class adds solve_into(),
// which calls cholmod_solve2 with result and workspace kept between calls
// (CHOLMOD User Guide, "cholmod_solve2: solve a linear system, reusing
// workspace"). After the first solve, solve_into() performs no heap
// allocation: the CHOLMOD common's malloc_count stays constant (tested).
//
// factor(A): symbolic analysis (fill-reducing ordering chosen by CHOLMOD) and
// the numeric LL' factorisation; refactor(A): numeric factorisation only, for
// a matrix with the same pattern. A is symmetric; its lower triangle is read.
//
// @throws adastab::DimensionError A not square / wrong-size right-hand side.
// @throws adastab::NumericalError the factorisation fails (A not positive
//         definite: CHOLMOD stops at a non-positive pivot; the column is in
//         the message), the factor is numerically singular (CHOLMOD's
//         reciprocal condition estimate (min L_jj / max L_jj)^2 <= n eps), or
//         a solve fails.
#pragma once

#include <Eigen/Core>
#include <Eigen/Sparse>
#include <limits>
#include <memory>
#include <string>

#include "adastab/core/error.hpp"

namespace adastab {
namespace structures {

class SparseCholesky {
 public:
  using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
  enum class Method { Simplicial, Supernodal };

  explicit SparseCholesky(Method method = Method::Simplicial);
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;
  /// A moved-from object may only be destroyed or assigned to.
  SparseCholesky(SparseCholesky&&) noexcept;
  SparseCholesky& operator=(SparseCholesky&&) noexcept;
  ~SparseCholesky();

  /// Symbolic analysis and numeric factorisation of A; `what` names A in
  /// error messages.
  void factor(const SparseMatrix& A, const std::string& what);

  /// Numeric factorisation of A, reusing the analysis of the last factor():
  /// A must have the same sparsity pattern (size and number of stored
  /// entries are checked).
  void refactor(const SparseMatrix& A, const std::string& what);

  Eigen::Index size() const noexcept { return n_; }

  /// CHOLMOD's reciprocal condition estimate (min L_jj / max L_jj)^2 of the
  /// last factorisation: a cheap lower-quality estimate, exact for diagonal A.
  double rcond_estimate();

  /// x = A^-1 b without heap allocation after the first call. b and x may alias.
  void solve_into(const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> x);

  /// X = A^-1 B through cholmod_solve (allocates; Eigen's CholmodDecomposition::solve).
  /// On a CHOLMOD failure info() becomes Eigen::NumericalIssue (no exception,
  /// as Eigen's solve).
  Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const;
  /// Eigen::Success after a successful factorisation / solve (Eigen's info()).
  Eigen::ComputationInfo info() const;

  /// Objects CHOLMOD currently holds (its malloc_count), to verify that
  /// repeated solves do not allocate.
  long long cholmod_malloc_count();

 private:
  struct Impl;  // Eigen::CholmodDecomposition and the solve workspace (src/structures/sparse_cholesky.cpp)
  void numeric(const SparseMatrix& A, const std::string& what);

  std::unique_ptr<Impl> impl_;
  bool analysed_ = false, factored_ = false;
  Eigen::Index n_ = 0, nnz_ = 0;
};

}  // namespace structures
}  // namespace adastab
