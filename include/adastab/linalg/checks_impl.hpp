#pragma once
// The bodies of the eigenvalue-based checks of linalg/checks.hpp: the PBH rank
// test, the spectral radius and the Gelfand bound.
#include "adastab/linalg/checks.hpp"

namespace adastab {
namespace linalg {
namespace detail {

/// Eigenvalues of a real square matrix (no eigenvectors).
template <typename Real>
Eigen::Matrix<std::complex<Real>, Eigen::Dynamic, 1> eigenvalues(const RealMatrix<Real>& A) {
  Eigen::EigenSolver<RealMatrix<Real>> es(A, /*computeEigenvectors=*/false);
  if (es.info() != Eigen::Success)
    throw NumericalError("eigenvalue computation (EigenSolver) did not converge");
  return es.eigenvalues();
}

template <typename Real>
bool pbh_full_rank(const RealMatrixRef<Real>& A_in, const RealMatrixRef<Real>& B_in, bool only_unstable,
                   TimeDomain domain, Real tol) {
  using Complex = std::complex<Real>;
  const Eigen::Index n = A_in.rows(), m = B_in.cols();
  // State balancing (powers of two, linalg/balance.hpp): rank [A - lambda I, B]
  // and the eigenvalues are invariant under x = D x_b, but ||A||_F, which sets
  // the margins below, is not. Unbalanced, a model in mixed units (the
  // building of Sec. 5.2 with forces in N: ||Ad||_F = 2e7) would take every
  // |lambda| >= 0.69 for marginal.
  const Eigen::Matrix<Real, Eigen::Dynamic, 1> d = balance_state<Real>(A_in, B_in, RealMatrix<Real>::Zero(0, n));
  const RealMatrix<Real> A = d.cwiseInverse().asDiagonal() * A_in * d.asDiagonal();
  const RealMatrix<Real> B = d.cwiseInverse().asDiagonal() * B_in;
  const Real normA = A.norm();
  const Real normB = B.norm();
  // Unit invariance: rank is unchanged by scaling B; scale it to ||A||_F.
  RealMatrix<Real> Bs = B;
  if (normB > Real(0)) Bs *= (normA > Real(0) ? normA : Real(1)) / normB;
  const Real scale = std::max(normA, Bs.norm());
  const Real threshold = tol * scale;
  const Real margin = tol * std::max(Real(1), normA);

  const auto lambdas = eigenvalues<Real>(A);
  // Cheap certificate first: sigma_min^2 = lambda_min(M M^H), with
  // M M^H = A A' - conj(lambda) A - lambda A' + |lambda|^2 I + Bs Bs' (the real
  // products formed once, O(n^2) per eigenvalue, then a Hermitian eigenvalue
  // solve). Its absolute error is bounded by delta (roundoff of the Gram
  // matrix and of the symmetric eigensolver); when lambda_min - delta clears
  // threshold^2 the rank is certainly full. Otherwise (a rank decision close
  // to the threshold) the singular value is computed accurately by a complex
  // JacobiSVD of M itself.
  const RealMatrix<Real> AAt = A * A.transpose();
  const RealMatrix<Real> BBt = Bs * Bs.transpose();
  const RealMatrix<Real> AAtBBt = AAt + BBt;
  const Real eps = std::numeric_limits<Real>::epsilon();
  // The complex factorisations run in double when Real is float: Eigen 3.4's
  // SSE kernels for std::complex<float> load one (4-byte aligned) with an
  // 8-byte load (misaligned, undefined behaviour; UndefinedBehaviorSanitizer
  // stops there). The extra precision only sharpens the rank decision.
  using Work = std::conditional_t<std::is_same<Real, float>::value, double, Real>;
  using WComplex = std::complex<Work>;
  using WMatrix = Eigen::Matrix<WComplex, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::Matrix<Work, Eigen::Dynamic, Eigen::Dynamic> Aw = A.template cast<Work>();
  const Eigen::Matrix<Work, Eigen::Dynamic, Eigen::Dynamic> AAtBBtw = AAtBBt.template cast<Work>();
  WMatrix G(n, n);
  WMatrix M(n, n + m);
  for (Eigen::Index i = 0; i < lambdas.size(); ++i) {
    const Complex lambda = lambdas(i);
    if (lambda.imag() < Real(0)) continue;  // conjugate pair: same singular values
    if (only_unstable) {
      const bool matters = domain == TimeDomain::Discrete ? std::abs(lambda) >= Real(1) - margin
                                                          : lambda.real() >= -margin;
      if (!matters) continue;
    }
    const Real size_bound = normA + std::abs(lambda) + Bs.norm();
    const Real delta = Real(32) * Real(n + m) * eps * size_bound * size_bound;
    const WComplex lw(static_cast<Work>(lambda.real()), static_cast<Work>(lambda.imag()));
    G = AAtBBtw.template cast<WComplex>() - std::conj(lw) * Aw.template cast<WComplex>() -
        lw * Aw.transpose().template cast<WComplex>();
    G.diagonal().array() += WComplex(std::norm(lw), Work(0));
    Eigen::SelfAdjointEigenSolver<WMatrix> es(G, Eigen::EigenvaluesOnly);
    if (es.info() == Eigen::Success && es.eigenvalues()(0) - Work(delta) > Work(threshold) * Work(threshold)) continue;

    M.leftCols(n) = Aw.template cast<WComplex>();
    M.leftCols(n).diagonal().array() -= lw;
    M.rightCols(m) = Bs.template cast<Work>().template cast<WComplex>();
    Eigen::JacobiSVD<WMatrix> svd(M);  // singular values only
    const Real sigma_min = static_cast<Real>(svd.singularValues()(n - 1));
    if (!(sigma_min > threshold)) return false;
  }
  return true;
}

template <typename Real>
Real spectral_radius(const RealMatrixRef<Real>& A) {
  check_square_finite("A", A);
  return eigenvalues<Real>(A).cwiseAbs().maxCoeff();
}

template <typename Real>
Real gelfand_bound(const RealMatrixRef<Real>& A, int k, GelfandNorm norm) {
  using Matrix = detail::RealMatrix<Real>;
  detail::check_square_finite("A", A);
  if (k < 1) throw InvalidArgument("k", "must be >= 1 (is " + std::to_string(k) + ")");

  // Represent a power as exp(log_scale) * M with ||M||_F = 1 (or M = 0).
  struct Scaled {
    Matrix M;
    Real log_scale;
    bool zero;
  };
  auto normalise = [](Matrix M, Real log_scale) -> Scaled {
    const Real f = M.norm();
    if (!(f > Real(0))) return Scaled{std::move(M), Real(0), true};
    M /= f;
    return Scaled{std::move(M), log_scale + std::log(f), false};
  };
  auto multiply = [&](const Scaled& x, const Scaled& y) -> Scaled {
    if (x.zero || y.zero) return Scaled{x.M, Real(0), true};
    return normalise(x.M * y.M, x.log_scale + y.log_scale);
  };

  Scaled base = normalise(Matrix(A), Real(0));
  if (base.zero) return Real(0);
  Scaled result{Matrix(), Real(0), false};
  bool have_result = false;
  for (unsigned e = static_cast<unsigned>(k);;) {
    if (e & 1u) {
      result = have_result ? multiply(result, base) : base;
      have_result = true;
      if (result.zero) return Real(0);  // A^j = 0 exactly (nilpotent)
    }
    e >>= 1u;
    if (e == 0u) break;
    base = multiply(base, base);
    if (base.zero) return Real(0);
  }
  Real unit_norm = Real(1);  // ||M||_F = 1 by construction
  if (norm == GelfandNorm::Spectral) {
    Eigen::JacobiSVD<Matrix> svd(result.M);
    unit_norm = svd.singularValues()(0);
  }
  if (!(unit_norm > Real(0))) return Real(0);
  return std::exp((result.log_scale + std::log(unit_norm)) / Real(k));
}

}  // namespace detail
}  // namespace linalg
}  // namespace adastab
