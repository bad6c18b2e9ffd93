// The CHOLMOD wrapper (adastab/structures/sparse_cholesky.hpp). Component
// adastab::sparse: the only place, with modal.cpp and newmark.cpp, that sees
// SuiteSparse headers.
#include "adastab/structures/sparse_cholesky.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/Sparse>
#include <cstring>
#include <limits>
#include <sstream>
#include <utility>

namespace adastab {
namespace structures {

// Derives from Eigen's decomposition for its protected factor (m_cholmodFactor),
// which cholmod_solve2 and cholmod_rcond need.
struct SparseCholesky::Impl
    : Eigen::CholmodDecomposition<Eigen::SparseMatrix<double, Eigen::ColMajor, int>, Eigen::Lower> {
  ~Impl() { free_workspace(); }

  cholmod_factor* factor_ptr() const { return this->m_cholmodFactor; }

  void free_workspace() {
    if (X_) cholmod_free_dense(&X_, &this->cholmod());
    if (Y_) cholmod_free_dense(&Y_, &this->cholmod());
    if (E_) cholmod_free_dense(&E_, &this->cholmod());
  }

  cholmod_dense* X_ = nullptr;
  cholmod_dense* Y_ = nullptr;
  cholmod_dense* E_ = nullptr;
};

SparseCholesky::SparseCholesky(Method method) : impl_(std::make_unique<Impl>()) {
  impl_->setMode(method == Method::Simplicial ? Eigen::CholmodSimplicialLLt : Eigen::CholmodSupernodalLLt);
  impl_->cholmod().print = 0;  // failures are reported by exceptions
}

SparseCholesky::SparseCholesky(SparseCholesky&&) noexcept = default;
SparseCholesky& SparseCholesky::operator=(SparseCholesky&&) noexcept = default;
SparseCholesky::~SparseCholesky() = default;

void SparseCholesky::factor(const SparseMatrix& A, const std::string& what) {
  if (A.rows() != A.cols() || A.rows() == 0)
    throw DimensionError(what, "must be square and non-empty");
  impl_->free_workspace();
  analysed_ = factored_ = false;
  if (A.nonZeros() == 0)
    throw NumericalError("CHOLMOD could not factorise " + what + ": it has no stored entry (zero matrix)");
  impl_->analyzePattern(A);
  if (impl_->factor_ptr() == nullptr || impl_->info() != Eigen::Success)
    throw NumericalError("CHOLMOD symbolic analysis of " + what + " failed (status " +
                         std::to_string(impl_->cholmod().status) + ")");
  analysed_ = true;
  n_ = A.rows();
  nnz_ = A.nonZeros();
  numeric(A, what);
}

void SparseCholesky::refactor(const SparseMatrix& A, const std::string& what) {
  if (!analysed_ || A.rows() != n_ || A.cols() != n_ || A.nonZeros() != nnz_)
    throw DimensionError(what, "must have the sparsity pattern of the matrix analysed by factor()");
  numeric(A, what);
}

double SparseCholesky::rcond_estimate() { return cholmod_rcond(impl_->factor_ptr(), &impl_->cholmod()); }

void SparseCholesky::solve_into(const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> x) {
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
  // CHOLMOD's simplicial cholmod_solve2 allocates its workspace Y as 4 x n
  // (d = 4) and leaves it shaped 1 x n after a one-column solve; the next
  // call's cholmod_ensure_dense then sees another shape and frees and
  // reallocates Y: two allocations per solve, invisible in Common->malloc_count
  // because each block is freed again (measured with the tests' process-wide
  // counter). Restoring the shape the block was allocated with lets the next
  // call reuse it; a call that wants another shape still reallocates.
  if (cholmod_dense* Y = impl_->Y_; Y != nullptr && Y->ncol == static_cast<std::size_t>(n_) && n_ > 0 &&
                                    Y->nrow * Y->ncol < Y->nzmax && Y->nzmax % Y->ncol == 0) {
    Y->nrow = Y->nzmax / Y->ncol;
    Y->d = Y->nrow;
  }
  const int ok = cholmod_solve2(CHOLMOD_A, impl_->factor_ptr(), &B, nullptr, &impl_->X_, nullptr, &impl_->Y_,
                                &impl_->E_, &impl_->cholmod());
  if (!ok || impl_->X_ == nullptr) throw NumericalError("CHOLMOD solve failed (cholmod_solve2)");
  std::memcpy(x.data(), impl_->X_->x, sizeof(double) * static_cast<std::size_t>(n_));
}

Eigen::MatrixXd SparseCholesky::solve(const Eigen::MatrixXd& B) const { return impl_->solve(B); }

Eigen::ComputationInfo SparseCholesky::info() const { return impl_->info(); }

long long SparseCholesky::cholmod_malloc_count() {
  return static_cast<long long>(impl_->cholmod().malloc_count);
}

void SparseCholesky::numeric(const SparseMatrix& A, const std::string& what) {
  factored_ = false;
  impl_->factorize(A);
  if (impl_->info() != Eigen::Success) {
    const long long minor = impl_->factor_ptr() ? static_cast<long long>(impl_->factor_ptr()->minor) : -1;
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

}  // namespace structures
}  // namespace adastab
