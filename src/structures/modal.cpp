// Subspace iteration for the lowest modes (adastab/structures/modal.hpp).
// Component adastab::sparse (the shift-inverted matrix is factorised by CHOLMOD).
#include "adastab/structures/modal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

namespace adastab {
namespace structures {

namespace detail {

double sparse_norm1(const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& A) {
  double m = 0.0;
  for (int j = 0; j < A.outerSize(); ++j) {
    double s = 0.0;
    for (Eigen::SparseMatrix<double, Eigen::ColMajor, int>::InnerIterator it(A, j); it; ++it)
      s += std::abs(it.value());
    m = std::max(m, s);
  }
  return m;
}

void require_sparse_symmetric(const char* name,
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

ModalResult lowest_modes(const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& K,
                         const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& M, int k,
                         const ModalOptions& options) {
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
