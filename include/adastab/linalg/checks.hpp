// adastab/linalg/checks.hpp -- system-theoretic checks: spectral radius, the
// Gelfand bound (thesis Eq. (3.68)) and the PBH tests of stabilisability,
// detectability, controllability and observability (thesis Eq. (3.37) and
// its continuous-time analogue).
//
//  * spectral_radius(A) = max |lambda_i(A)|, eigenvalues by Eigen::EigenSolver
//    (real Schur form, O(n^3)).
//  * gelfand_bound(A, k) = ||A^k||^{1/k}, Eq. (3.68). For every k >= 1 and every
//    submultiplicative norm, rho(A) <= ||A^k||^{1/k} (rho(A)^k = rho(A^k) <=
//    ||A^k||), with equality for normal A in the 2-norm, and the limit k -> inf
//    is rho(A). (The thesis writes ">"; it is ">=": for a normal matrix the
//    2-norm bound is exact for every k.) Along k = 1, 2, 4, ... the sequence is
//    non-increasing: ||A^{2k}||^{1/2k} <= (||A^k||^2)^{1/2k}.
//    A^k is formed by binary powering (square-and-multiply: pure repeated
//    squaring when k is a power of two, O(log k) products in general), with the
//    running power renormalised to unit Frobenius norm after every product and
//    its logarithmic scale carried separately, so that neither overflow nor
//    underflow can occur for any k (an underflowed power would give 0, which is
//    not an upper bound). The norm is the induced 2-norm (largest singular
//    value, JacobiSVD) by default, or the Frobenius norm (cheaper, O(n^2),
//    looser by at most sqrt(n)); both bound rho from above. Computed in floating
//    point, the bound holds up to roundoff: for a normal matrix it can come out
//    below rho by a few ulps times k.
//  * PBH tests. (A, B) is
//      controllable  iff rank [A - lambda I, B] = n for every eigenvalue lambda of A,
//      stabilisable  iff the same holds for every lambda with |lambda| >= 1
//                    (Discrete, Eq. (3.37)) or Re lambda >= 0 (Continuous);
//    (A, C) is observable / detectable iff (A', C') is controllable / stabilisable.
//
// Tolerances (rank decisions in floating point are inherently tolerance-based):
//  The state is first balanced (linalg/balance.hpp, exact powers of two):
//  the rank and the eigenvalues do not change, and the norms below become
//  those of the balanced model, so the answer does not depend on the units of
//  the states either (a model with forces in N beside metres has ||A|| ~ 1e7).
//  All norms below are of the balanced A and B. Let tol be the relative tolerance (default sqrt(eps): 1.5e-8 in double,
//  3.5e-4 in float). Since the rank of [A - lambda I, B] does not depend on the
//  scaling of B's columns, B is first scaled to the Frobenius norm of A (so the
//  answer does not depend on the input units; if A = 0, to unit norm), then
//    rank deficient  <=>  sigma_min([A - lambda I, B_s]) <= tol * s,
//    s = max(||A||_F, ||B_s||_F),
//  sigma_min the n-th singular value. It is first bounded from below cheaply
//  through the Hermitian eigenvalues of M M^H with a rigorous roundoff margin;
//  only when that certificate is inconclusive (sigma_min within roughly
//  sqrt(32 (n+m)) times the threshold) is the complex JacobiSVD of M computed,
//  so the decision is that of the SVD. Eigenvalues near the
//  stability boundary count as unstable ("matter"):
//    Discrete:   |lambda| >= 1 - tol * max(1, ||A||_F),
//    Continuous: Re lambda >= -tol * max(1, ||A||_F).
//  The margin is sqrt(eps)-sized on purpose: a 2x2 Jordan block (a rigid-body
//  mode: lambda = 0 in continuous time, 1 in discrete time) is computed with an
//  eigenvalue error of order sqrt(eps) ||A||, and a mode that is numerically on
//  the boundary must be tested, not skipped. The default therefore leans
//  towards "not stabilisable" for modes that are uncontrollable within roundoff
//  and within sqrt(eps) of the boundary; a caller that knows better passes tol.
//  One PBH rank test is done per eigenvalue (one of each complex-conjugate
//  pair), each an O(n^3) Hermitian eigenvalue solve (plus an SVD when close
//  to the threshold): O(n^4) for controllability, only over the (marginally)
//  unstable eigenvalues for stabilisability.
//
// Preconditions: A square, non-empty, finite; B with n rows / C with n columns,
// finite; k >= 1; tol (if given) finite and in (0, 1).
// @throws adastab::DimensionError   non-square/empty A, non-conforming B or C.
// @throws adastab::InvalidArgument  non-finite entries, k < 1, tol out of range.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/linalg/balance.hpp"

namespace adastab {
namespace linalg {

/// Time domain of a PBH test: which eigenvalues count as unstable.
enum class TimeDomain {
  Continuous,  ///< x' = A x: unstable iff Re lambda >= 0
  Discrete     ///< x(k+1) = A x(k): unstable iff |lambda| >= 1 (Eq. (3.37))
};

/// Norm used by gelfand_bound().
enum class GelfandNorm {
  Spectral,  ///< induced 2-norm (largest singular value), the tightest; O(n^3)
  Frobenius  ///< Frobenius norm, O(n^2), >= the 2-norm by at most sqrt(n)
};

namespace detail {

template <typename Real>
using RealMatrix = Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>;
template <typename Real>
using ComplexMatrix = Eigen::Matrix<std::complex<Real>, Eigen::Dynamic, Eigen::Dynamic>;

template <typename DerivedA>
void check_square_finite(const char* name, const Eigen::MatrixBase<DerivedA>& A) {
  require_square(name, A);
  require_finite(name, A);
}

template <typename Real>
Real resolve_tolerance(const std::optional<Real>& tol) {
  if (!tol) return std::sqrt(std::numeric_limits<Real>::epsilon());
  const Real t = *tol;
  if (!(std::isfinite(static_cast<double>(t)) && t > Real(0) && t < Real(1)))
    throw InvalidArgument("tol", "must be finite and in (0, 1)");
  return t;
}

template <typename Real>
using RealMatrixRef = Eigen::Ref<const RealMatrix<Real>>;

// The Scalar-typed kernels behind the public functions below (bodies in
// linalg/checks_impl.hpp, double compiled in src/linalg/checks.cpp).

/// PBH core: is rank [A - lambda I, B] = n for every eigenvalue that matters?
/// `only_unstable` selects stabilisability (true) vs controllability (false).
template <typename Real>
bool pbh_full_rank(const RealMatrixRef<Real>& A_in, const RealMatrixRef<Real>& B_in, bool only_unstable,
                   TimeDomain domain, Real tol);
/// spectral_radius() with its argument checks.
template <typename Real>
Real spectral_radius(const RealMatrixRef<Real>& A);
/// gelfand_bound() with its argument checks.
template <typename Real>
Real gelfand_bound(const RealMatrixRef<Real>& A, int k, GelfandNorm norm);

template <typename DerivedA, typename DerivedB>
void check_pair_input(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& B,
                      const char* bname) {
  check_square_finite("A", A);
  if (B.rows() != A.rows())
    throw DimensionError(bname, "must have " + std::to_string(A.rows()) + " rows (is " +
                                    ::adastab::detail::dims(B.rows(), B.cols()) + ")");
  require_finite(bname, B);
}

template <typename DerivedA, typename DerivedC>
void check_pair_output(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedC>& C,
                       const char* cname) {
  check_square_finite("A", A);
  if (C.cols() != A.cols())
    throw DimensionError(cname, "must have " + std::to_string(A.cols()) + " columns (is " +
                                    ::adastab::detail::dims(C.rows(), C.cols()) + ")");
  require_finite(cname, C);
}

}  // namespace detail

/// Spectral radius rho(A) = max_i |lambda_i(A)| (Eigen::EigenSolver).
/// @throws DimensionError (A not square / empty), InvalidArgument (non-finite),
///         NumericalError (eigenvalue iteration did not converge).
template <typename DerivedA>
typename DerivedA::RealScalar spectral_radius(const Eigen::MatrixBase<DerivedA>& A) {
  using Real = typename DerivedA::RealScalar;
  static_assert(!Eigen::NumTraits<typename DerivedA::Scalar>::IsComplex,
                "spectral_radius: real matrices only");
  return detail::spectral_radius<Real>(A);
}

/// Gelfand bound ||A^k||^{1/k} >= rho(A), Eq. (3.68), k >= 1; converges to rho(A)
/// as k -> inf, non-increasing along k = 1, 2, 4, ... . Norm: induced 2-norm by
/// default (see the header comment for the algorithm and the overflow guard).
/// @throws DimensionError (A not square / empty), InvalidArgument (non-finite A, k < 1).
template <typename DerivedA>
typename DerivedA::RealScalar gelfand_bound(const Eigen::MatrixBase<DerivedA>& A, int k,
                                            GelfandNorm norm = GelfandNorm::Spectral) {
  using Real = typename DerivedA::RealScalar;
  static_assert(!Eigen::NumTraits<typename DerivedA::Scalar>::IsComplex,
                "gelfand_bound: real matrices only");
  return detail::gelfand_bound<Real>(A, k, norm);
}

/// PBH stabilisability of (A, B), Eq. (3.37) (Discrete, default) or its
/// continuous analogue: rank [A - lambda I, B] = n for every eigenvalue with
/// |lambda| >= 1 (Discrete) / Re lambda >= 0 (Continuous). `tol`: relative
/// tolerance of the rank decision and of the stability margin (default
/// sqrt(eps); see the header comment).
/// @throws DimensionError, InvalidArgument, NumericalError (eigenvalues).
template <typename DerivedA, typename DerivedB>
bool is_stabilizable(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& B,
                     TimeDomain domain = TimeDomain::Discrete,
                     std::optional<typename DerivedA::RealScalar> tol = std::nullopt) {
  using Real = typename DerivedA::RealScalar;
  static_assert(std::is_same<typename DerivedA::Scalar, typename DerivedB::Scalar>::value,
                "is_stabilizable: A and B must have the same Scalar type");
  detail::check_pair_input(A, B, "B");
  const Real t = detail::resolve_tolerance<Real>(tol);
  return detail::pbh_full_rank<Real>(A, B, true, domain, t);
}

/// PBH detectability of (A, C): (A', C') stabilisable. Domain and tol as for
/// is_stabilizable(). @throws DimensionError, InvalidArgument, NumericalError.
template <typename DerivedA, typename DerivedC>
bool is_detectable(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedC>& C,
                   TimeDomain domain = TimeDomain::Discrete,
                   std::optional<typename DerivedA::RealScalar> tol = std::nullopt) {
  using Real = typename DerivedA::RealScalar;
  static_assert(std::is_same<typename DerivedA::Scalar, typename DerivedC::Scalar>::value,
                "is_detectable: A and C must have the same Scalar type");
  detail::check_pair_output(A, C, "C");
  const Real t = detail::resolve_tolerance<Real>(tol);
  return detail::pbh_full_rank<Real>(A.transpose(), C.transpose(), true, domain, t);
}

/// PBH controllability of (A, B): rank [A - lambda I, B] = n for every
/// eigenvalue of A (the same test in both time domains).
/// @throws DimensionError, InvalidArgument, NumericalError.
template <typename DerivedA, typename DerivedB>
bool is_controllable(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& B,
                     std::optional<typename DerivedA::RealScalar> tol = std::nullopt) {
  using Real = typename DerivedA::RealScalar;
  static_assert(std::is_same<typename DerivedA::Scalar, typename DerivedB::Scalar>::value,
                "is_controllable: A and B must have the same Scalar type");
  detail::check_pair_input(A, B, "B");
  const Real t = detail::resolve_tolerance<Real>(tol);
  return detail::pbh_full_rank<Real>(A, B, false, TimeDomain::Discrete, t);
}

/// PBH observability of (A, C): (A', C') controllable.
/// @throws DimensionError, InvalidArgument, NumericalError.
template <typename DerivedA, typename DerivedC>
bool is_observable(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedC>& C,
                   std::optional<typename DerivedA::RealScalar> tol = std::nullopt) {
  using Real = typename DerivedA::RealScalar;
  static_assert(std::is_same<typename DerivedA::Scalar, typename DerivedC::Scalar>::value,
                "is_observable: A and C must have the same Scalar type");
  detail::check_pair_output(A, C, "C");
  const Real t = detail::resolve_tolerance<Real>(tol);
  return detail::pbh_full_rank<Real>(A.transpose(), C.transpose(), false, TimeDomain::Discrete, t);
}

}  // namespace linalg
}  // namespace adastab

#include "adastab/linalg/checks_impl.hpp"  // bodies: other Scalar types instantiate implicitly
namespace adastab {
namespace linalg {
namespace detail {
extern template bool pbh_full_rank<double>(const RealMatrixRef<double>&, const RealMatrixRef<double>&, bool,
                                           TimeDomain, double);
extern template double spectral_radius<double>(const RealMatrixRef<double>&);
extern template double gelfand_bound<double>(const RealMatrixRef<double>&, int, GelfandNorm);
}  // namespace detail
}  // namespace linalg
}  // namespace adastab
