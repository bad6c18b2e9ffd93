// adastab/structures/sparse_cholesky.hpp -- CHOLMOD Cholesky LL' (Eigen's
// CholmodSupport, Eigen::CholmodDecomposition) with an allocation-free
// repeated solve.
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

#include <Eigen/CholmodSupport>
#include <Eigen/Sparse>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>

#include "adastab/core/error.hpp"

namespace adastab {
namespace structures {

class SparseCholesky : public Eigen::CholmodDecomposition<Eigen::SparseMatrix<double, Eigen::ColMajor, int>,
                                                            Eigen::Lower> {
  using Base = Eigen::CholmodDecomposition<Eigen::SparseMatrix<double, Eigen::ColMajor, int>, Eigen::Lower>;

 public:
  using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
  enum class Method { Simplicial, Supernodal };

  explicit SparseCholesky(Method method = Method::Simplicial) {
    this->setMode(method == Method::Simplicial ? Eigen::CholmodSimplicialLLt : Eigen::CholmodSupernodalLLt);
    this->cholmod().print = 0;  // failures are reported by exceptions
  }
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;
  ~SparseCholesky() { free_workspace(); }

  /// Symbolic analysis and numeric factorisation of A; `what` names A in
  /// error messages.
  void factor(const SparseMatrix& A, const std::string& what) {
    if (A.rows() != A.cols() || A.rows() == 0)
      throw DimensionError(what, "must be square and non-empty");
    free_workspace();
    analysed_ = factored_ = false;
    if (A.nonZeros() == 0)
      throw NumericalError("CHOLMOD could not factorise " + what + ": it has no stored entry (zero matrix)");
    this->analyzePattern(A);
    if (this->m_cholmodFactor == nullptr || this->info() != Eigen::Success)
      throw NumericalError("CHOLMOD symbolic analysis of " + what + " failed (status " +
                           std::to_string(this->cholmod().status) + ")");
    analysed_ = true;
    n_ = A.rows();
    nnz_ = A.nonZeros();
    numeric(A, what);
  }

  /// Numeric factorisation of A, reusing the analysis of the last factor():
  /// A must have the same sparsity pattern (size and number of stored
  /// entries are checked).
  void refactor(const SparseMatrix& A, const std::string& what) {
    if (!analysed_ || A.rows() != n_ || A.cols() != n_ || A.nonZeros() != nnz_)
      throw DimensionError(what, "must have the sparsity pattern of the matrix analysed by factor()");
    numeric(A, what);
  }

  Eigen::Index size() const noexcept { return n_; }

  /// CHOLMOD's reciprocal condition estimate (min L_jj / max L_jj)^2 of the
  /// last factorisation: a cheap lower-quality estimate, exact for diagonal A.
  double rcond_estimate() { return cholmod_rcond(this->m_cholmodFactor, &this->cholmod()); }

  /// x = A^-1 b without heap allocation after the first call. b and x may alias.
  void solve_into(const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> x) {
    if (!factored_) throw NumericalError("SparseCholesky::solve_into: no successful factorisation");
    if (b.size() != n_ || x.size() != n_) throw DimensionError("b", "size must match the factorised matrix");
    cholmod_dense B;
    B.nrow = static_cast<std::size_t>(n_);
    B.ncol = 1;
    B.nzmax = static_cast<std::size_t>(n_);
    B.d = static_cast<std::size_t>(n_);
    B.x = const_cast<double*>(b.data());
    B.z = nullptr;
    B.xtype = CHOLMOD_REAL;
    B.dtype = CHOLMOD_DOUBLE;
    const int ok = cholmod_solve2(CHOLMOD_A, this->m_cholmodFactor, &B, nullptr, &X_, nullptr, &Y_, &E_,
                                  &this->cholmod());
    if (!ok || X_ == nullptr) throw NumericalError("CHOLMOD solve failed (cholmod_solve2)");
    std::memcpy(x.data(), X_->x, sizeof(double) * static_cast<std::size_t>(n_));
  }

  /// Objects CHOLMOD currently holds (its malloc_count), to verify that
  /// repeated solves do not allocate.
  long long cholmod_malloc_count() { return static_cast<long long>(this->cholmod().malloc_count); }

 private:
  void numeric(const SparseMatrix& A, const std::string& what) {
    factored_ = false;
    this->factorize(A);
    if (this->info() != Eigen::Success) {
      const long long minor =
          this->m_cholmodFactor ? static_cast<long long>(this->m_cholmodFactor->minor) : -1;
      throw NumericalError("CHOLMOD could not factorise " + what +
                           ": not positive definite (non-positive pivot at column " +
                           std::to_string(minor) + " of " + std::to_string(static_cast<long long>(n_)) +
                           "; the matrix is indefinite or singular)");
    }
    // A positive semidefinite but singular A (an unrestrained rigid-body
    // motion, a mechanism) may pass with a roundoff-sized pivot; reject it.
    const double rc = rcond_estimate();
    if (!(rc > static_cast<double>(n_) * std::numeric_limits<double>::epsilon())) {
      std::ostringstream m;
      m << "CHOLMOD factor of " << what << " is numerically singular (reciprocal condition estimate "
        << rc << " <= n eps): is every rigid-body motion restrained?";
      throw NumericalError(m.str());
    }
    factored_ = true;
  }

  void free_workspace() {
    if (X_) cholmod_free_dense(&X_, &this->cholmod());
    if (Y_) cholmod_free_dense(&Y_, &this->cholmod());
    if (E_) cholmod_free_dense(&E_, &this->cholmod());
  }

  bool analysed_ = false, factored_ = false;
  Eigen::Index n_ = 0, nnz_ = 0;
  cholmod_dense* X_ = nullptr;
  cholmod_dense* Y_ = nullptr;
  cholmod_dense* E_ = nullptr;
};

}  // namespace structures
}  // namespace adastab
