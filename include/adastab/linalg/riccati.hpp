// adastab/linalg/riccati.hpp -- algebraic and difference Riccati equations.
//
// Three solvers, all templated on the real Scalar (double and long double are
// tested, float compiles and is smoke-tested):
//
//  * solve_dare(A, B, Q, R, options): the discrete algebraic Riccati equation
//    (thesis Eq. (3.34), with the transposes of docs/interpretations.md#riccati-transposes corrected)
//        A'PA - P - (A'PB + N)(R + B'PB)^-1 (B'PA + N') + Q = 0,
//        K = (R + B'PB)^-1 (B'PA + N'),          u = -K x,
//    and, with options.alpha < 1, the same equation for the shifted pair
//    (alpha A, alpha B) -- the "DARE with decay" Eq. (3.46): the gain of the
//    shifted problem is K = alpha^2 (R + alpha^2 B'PB)^-1 B'PA, and applied to
//    the ORIGINAL system it minimises sum_k alpha^(2k) (x'Qx + u'Ru + 2x'Nu).
//    The cross term N enters the shifted problem as given (that is exactly the
//    discounted cost with cross term N, since y = alpha^k x, w = alpha^k u
//    leave x'Nu's weight at alpha^(2k)).
//  * solve_care(A, B, Q, R, options): the continuous algebraic Riccati equation
//        A'P + PA - (PB + N) R^-1 (B'P + N') + Q = 0,   K = R^-1 (B'P + N').
//    options.alpha must be 1 here: the continuous decay of Sec. 3.4 is a shift
//    of A by a multiple of I (exp(2 alpha t)), a different thing, kept apart by
//    name (docs/interpretations.md#discrete-and-continuous-alpha-shift);
//    pass A - alpha I yourself.
//  * solve_dre(A, B, Q, R, horizon, terminal, options): the finite-horizon
//    backward recursion of Eq. (3.28)/(3.29) (transposes corrected):
//        P(T) = terminal,
//        K(k) = (R + B'P(k+1)B)^-1 (B'P(k+1)A + N'),
//        P(k) = Q + A'P(k+1)A - (A'P(k+1)B + N) K(k),   k = T-1, ..., 0.
//
// Algorithm of the algebraic equations: a direct method, the structure-
// preserving doubling algorithm (SDA), followed -- only when the SDA result
// does not already meet the residual tolerance -- by Newton refinement.
//  1. The cross term is removed: A_ = A - B R^-1 N', Q_ = Q - N R^-1 N',
//     G = B R^-1 B' (R^-1 applied through its Cholesky factor, so G and Q_ are
//     symmetric by construction). N changes neither P nor the closed loop.
//  2. DARE: SDA (Chu, Fan, Lin, Wang 2004; Lin & Xu 2006), A0 = A_, G0 = G,
//     H0 = Q_, W = I + G_k H_k,
//        A_{k+1} = A_k W^-1 A_k,   G_{k+1} = G_k + A_k W^-1 G_k A_k',
//        H_{k+1} = H_k + A_k' H_k W^-1 A_k   -> P  (quadratically).
//     One LU of W per step solves for [A_k, G_k] at once; the two symmetric
//     updates are formed as triangular products (half the flops) and mirrored.
//     No inverse of A is needed: a singular A (rigid-body / delay modes) is fine.
//     CARE: SDA after the Cayley transform (Chu, Fan, Lin 2005, "A structure-
//     preserving doubling algorithm for continuous-time algebraic Riccati
//     equations", LAA 396): with gamma > 0, A_g = A_ - gamma I,
//     W_g = A_g' + Q_ A_g^-1 G,
//        A0 = I + 2 gamma W_g^-T,   G0 = 2 gamma A_g^-1 G W_g^-1,
//        H0 = 2 gamma W_g^-1 Q_ A_g^-1,
//     which maps the stable closed-loop eigenvalues lambda to
//     (lambda + gamma)/(lambda - gamma) inside the unit disc; then the DARE SDA.
//     gamma is chosen from the open-loop spectrum of A_ (reflected into the
//     left half plane) to minimise the largest Cayley contraction factor over
//     a logarithmic grid, and moved when A_g or W_g is ill-conditioned. We use
//     SDA rather than the Hamiltonian sign function because it shares one
//     kernel with the DARE, works on n x n (not 2n x 2n) matrices and keeps
//     G_k, H_k symmetric positive semidefinite throughout.
//     Stopping: the relative change ||H_{k+1} - H_k||_F / ||H_{k+1}||_F. Once
//     it is below sqrt(eps) (the next change is then ~eps by quadratic
//     convergence) the residual of the ORIGINAL equation is evaluated after
//     every step and the iteration stops when it meets the tolerance, or when
//     the change is below n eps; at most options.max_iterations steps.
//  3. Newton refinement, at most options.max_refinement_steps steps, each
//     accepted only if it lowers the residual: Hewer (1971) for the DARE --
//     Acl = A - B K(P), solve the Stein equation Acl' X Acl - X + Res(P) = 0
//     (linalg/stein.hpp), P += X; Kleinman (1968) for the CARE -- solve the
//     Lyapunov equation Acl' X + X Acl + Res(P) = 0 (linalg/lyapunov.hpp).
//     A step whose Stein / Lyapunov equation throws ends the refinement and
//     is reported (RiccatiResult::refinement_failed, refinement_failure),
//     never silently.
//  4. The result is symmetrised, the closed-loop eigenvalues are computed and
//     the result is returned only if it is stabilising and meets the residual
//     tolerance.
//  5. CARE fallback (options.method = Automatic): when the doubling throws
//     (breakdown, no usable Cayley shift, no convergence) or its refined
//     result fails step 4, the stabilising solution is computed from the
//     ordered Schur form of the balanced Hamiltonian (Laub 1979;
//     linalg/hamiltonian.hpp), refined by Kleinman steps as in 3 and put
//     through the same step 4; RiccatiResult::method and fallback_reason say
//     that this happened. Examples: CAREX 12 (Benner, Laub, Mehrmann 1995;
//     entries ~1e12: the doubling's iterate overflows) and CAREX 17 at
//     n = 21 (the doubling converges to a non-stabilising solution).
//  6. Conditioning. A residual of a few eps does not make P accurate: to
//     first order the error is Omega^-1(Res), with Omega the closed-loop
//     Lyapunov operator Z -> Acl' Z + Z Acl (CARE) resp. Stein operator
//     Z -> Acl' Z Acl - Z (DARE), whose eigenvalues are lambda_i + lambda_j
//     resp. lambda_i lambda_j - 1 over the closed-loop eigenvalues. With
//     sep_est = min |lambda_i + lambda_j| resp. min |1 - lambda_i lambda_j|
//     (a lower bound of ||Omega^-1||^-1, equal to it for a normal closed
//     loop) the estimate is
//       forward_error_estimate = max(relative residual, eps) * scale / (sep_est ||P||_F),
//     scale being the denominator of the relative residual below. It costs
//     O(n^2) on the eigenvalues step 4 already has. A result whose estimate
//     exceeds options.max_forward_error (1e-6 in double) is not returned:
//     NumericalError. Example: CAREX 14 (a closed-loop pole at -5e-13;
//     estimate 1.3e-3, true error of the best double result 3.5e-4).
//     CARE under Automatic: when the doubling's accepted result has an
//     estimate above 1e-4 * max_forward_error (1e-10 in double), the Schur
//     method of step 5 is run too and its result is returned if it passes
//     the same tests with a residual at most 10x the doubling's; on such
//     problems the Cayley transform can cost digits the residual does not
//     show (CAREX 10: doubling 7.9e-10, Schur 2.4e-16, residuals 1.2e-16
//     and 1.1e-16). fallback_reason then says so.
//     The estimate is a lower bound of the first-order bound: a strongly
//     non-normal closed loop can make the true error larger (CAREX 17 at
//     n = 21: estimate 9e-13, true error 5.2e-9).
//
// Relative residual (what options.residual_tolerance bounds), with
// M = (A'PB + N)(R + B'PB)^-1 (B'PA + N') resp. M = (PB + N) R^-1 (B'P + N'):
//   DARE  ||Res||_F / (||Q||_F + ||A'PA||_F + ||P||_F + ||M||_F)
//   CARE  ||Res||_F / (||Q||_F + 2 ||A'P||_F + ||M||_F)
// (for alpha < 1, A and B stand for alpha A and alpha B). This is the backward
// error of P relative to the terms of the equation: a residual of a few eps
// is the best any method can reach.
//
// Preconditions (checked once, in this order; each failure names the argument):
//   A square, non-empty; B with A's rows and >= 1 column; Q n x n; R m x m;
//   options.N empty or n x m (DimensionError); all entries finite
//   (InvalidArgument); Q symmetric positive semidefinite and R symmetric
//   positive definite with the scale-aware tolerances of core/checks.hpp
//   (InvalidArgument); with N != 0, Q - N R^-1 N' positive semidefinite
//   (InvalidArgument naming "options.N"); alpha finite in (0, 1] (DARE) or
//   exactly 1 (CARE), residual_tolerance finite > 0, max_forward_error > 0
//   (not NaN; +inf allowed), max_iterations >= 1,
//   max_refinement_steps >= 0 (InvalidArgument naming the option); when
//   options.check_assumptions: (A_, B) stabilisable and (A_, Q_^{1/2})
//   detectable -- for the shifted pair (alpha A, alpha B) when alpha < 1 --
//   with the PBH tests of linalg/checks.hpp in the right time domain
//   (NotWellPosedError naming "(A, B)" resp. "(A, Q)").
// @throws adastab::DimensionError     non-conforming sizes.
// @throws adastab::InvalidArgument    non-finite entries, Q/R/N/options as above.
// @throws adastab::NotWellPosedError  not stabilisable / not detectable.
// @throws adastab::NumericalError     the doubling did not converge within
//   max_iterations (or broke down: singular W, non-finite iterate), the result
//   is not stabilising (closed-loop spectral radius >= 1 / max Re >= 0), or the
//   final relative residual exceeds residual_tolerance, or the estimated
//   forward error exceeds max_forward_error (step 6) -- for the CARE under
//   Automatic: both methods failed, and the message gives both reasons; the
//   message carries the residual. A returned P is always finite, symmetric
//   and stabilising.
// @throws adastab::InvalidArgument    options.method = HamiltonianSchur for the DARE.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/linalg/checks.hpp"
#include "adastab/linalg/hamiltonian.hpp"
#include "adastab/linalg/lyapunov.hpp"
#include "adastab/linalg/stein.hpp"

namespace adastab {
namespace linalg {

/// Algorithm selection (RiccatiOptions::method) and report
/// (RiccatiResult::method).
enum class RiccatiMethod {
  Automatic,        ///< options only: doubling first, Hamiltonian Schur as the CARE's fallback
  Doubling,         ///< structure-preserving doubling (after the Cayley transform for the CARE)
  HamiltonianSchur  ///< ordered Schur form of the balanced Hamiltonian (CARE only; linalg/hamiltonian.hpp)
};

/// Default relative residual tolerance: 1e-11 in double, scaled with the
/// machine epsilon for other types (about 5e-15 in x87 long double, 5e-3 in
/// float).
template <typename Scalar>
Scalar default_riccati_tolerance() {
  return Scalar(1e-11L * (static_cast<long double>(std::numeric_limits<Scalar>::epsilon()) /
                          static_cast<long double>(std::numeric_limits<double>::epsilon())));
}

/// Default bound on the estimated forward error (step 6 of the header
/// comment): 1e-6 in double, scaled with the machine epsilon for other types
/// (about 5e-10 in x87 long double) and capped at 0.1 (float).
template <typename Scalar>
Scalar default_max_forward_error() {
  const long double r = static_cast<long double>(std::numeric_limits<Scalar>::epsilon()) /
                        static_cast<long double>(std::numeric_limits<double>::epsilon());
  return Scalar(std::min(1e-6L * r, 0.1L));
}

/// Options of solve_dare() / solve_care().
template <typename Scalar>
struct RiccatiOptions {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  /// Cross weight N (n x m) of the cost x'Qx + u'Ru + 2 x'N u; empty = 0.
  Matrix N;
  /// Discrete alpha shift (0, 1]: solve the DARE of (alpha A, alpha B),
  /// Eq. (3.46). Must be 1 for solve_care().
  Scalar alpha = Scalar(1);
  /// Bound on the final relative residual (see the header comment).
  Scalar residual_tolerance = default_riccati_tolerance<Scalar>();
  /// Cap on the doubling steps (quadratic convergence: ~10-30 are typical).
  int max_iterations = 100;
  /// Cap on the Newton (Hewer / Kleinman) refinement steps.
  int max_refinement_steps = 5;
  /// Run the PBH stabilisability / detectability tests before solving.
  bool check_assumptions = true;
  /// Take at least one Newton step even when the doubling result already
  /// meets the tolerance (costs a Schur factorisation; may reduce the forward
  /// error on ill-conditioned problems).
  bool always_refine = false;
  /// Which algorithm solve_care uses: Automatic (the doubling, and the
  /// Hamiltonian Schur method when the doubling breaks down or its result
  /// fails the acceptance tests), or one of the two alone (for comparisons).
  /// solve_dare accepts Automatic and Doubling only.
  RiccatiMethod method = RiccatiMethod::Automatic;
  /// Bound on the estimated relative forward error of the result (step 6 of
  /// the header comment): above it the problem is too ill-conditioned for
  /// the working precision and the solver throws NumericalError instead of
  /// returning an inaccurate P. +inf switches the check off.
  Scalar max_forward_error = default_max_forward_error<Scalar>();
};

/// Result of solve_dare() / solve_care().
template <typename Scalar>
struct RiccatiResult {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using ComplexVector = Eigen::Matrix<std::complex<Scalar>, Eigen::Dynamic, 1>;
  Matrix P;  ///< stabilising solution, symmetric positive semidefinite
  Matrix K;  ///< optimal gain, u = -K x (m x n)
  /// Eigenvalues of A - B K (for alpha < 1: of alpha (A - B K), the shifted
  /// closed loop, which is the one guaranteed to be stable; divide by alpha
  /// for the closed loop of the original system).
  ComplexVector closed_loop_eigenvalues;
  Scalar relative_residual = Scalar(0);  ///< final relative residual
  int iterations = 0;                    ///< doubling steps (0 when the Schur method alone was used)
  int refinement_steps = 0;              ///< accepted Newton steps
  /// The algorithm whose result (after refinement) was returned.
  RiccatiMethod method = RiccatiMethod::Doubling;
  /// Why the doubling's result was not used when method is HamiltonianSchur
  /// under RiccatiMethod::Automatic (the doubling's exception message or the
  /// acceptance test it failed); empty otherwise.
  std::string fallback_reason;
  /// True when a Newton refinement step could not be computed: its Stein
  /// (DARE) or Lyapunov (CARE) equation threw (numerically singular closed
  /// loop, e.g. a mode within ~eps ||A|| of the stability boundary, or a
  /// Schur form that did not converge). Refinement stopped there; the
  /// returned P still passed every acceptance test of the header comment.
  bool refinement_failed = false;
  std::string refinement_failure;  ///< the message of that exception (empty if none)
  /// First-order estimate of the relative forward error ||P - X||_F / ||X||_F
  /// (step 6 of the header comment): max(relative_residual, eps) times the
  /// residual's scale over sep_est ||P||_F.
  Scalar forward_error_estimate = Scalar(0);
};

/// Options of solve_dre().
template <typename Scalar>
struct DreOptions {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Matrix N;                      ///< cross weight (n x m); empty = 0
  bool store_all_P = false;      ///< also return P(0), ..., P(T)
};

/// Result of solve_dre().
template <typename Scalar>
struct DreResult {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  std::vector<Matrix> K;  ///< K[k], k = 0..T-1; K[0] is what a receding-horizon controller applies
  Matrix P0;              ///< P(0)
  std::vector<Matrix> P;  ///< P[k], k = 0..T (only with store_all_P)
};

namespace riccati_detail {

template <typename Scalar>
using RMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
template <typename Scalar>
using MatrixRef = Eigen::Ref<const RMatrix<Scalar>>;

// The Scalar-typed solvers behind solve_dare(), solve_care() and solve_dre()
// below (bodies in linalg/riccati_impl.hpp, double compiled in
// src/linalg/riccati.cpp).
template <typename Scalar>
RiccatiResult<Scalar> solve_dare(const MatrixRef<Scalar>& A_in, const MatrixRef<Scalar>& B_in,
                                 const MatrixRef<Scalar>& Q_in, const MatrixRef<Scalar>& R_in,
                                 const RiccatiOptions<Scalar>& options);
template <typename Scalar>
RiccatiResult<Scalar> solve_care(const MatrixRef<Scalar>& A_in, const MatrixRef<Scalar>& B_in,
                                 const MatrixRef<Scalar>& Q_in, const MatrixRef<Scalar>& R_in,
                                 const RiccatiOptions<Scalar>& options);
template <typename Scalar>
DreResult<Scalar> solve_dre(const MatrixRef<Scalar>& A_in, const MatrixRef<Scalar>& B_in,
                            const MatrixRef<Scalar>& Q_in, const MatrixRef<Scalar>& R_in, int horizon,
                            const MatrixRef<Scalar>& terminal_in, const DreOptions<Scalar>& options);

}  // namespace riccati_detail

/// Discrete algebraic Riccati equation, Eq. (3.34) / with alpha shift (3.46).
/// See the header comment for the equation, algorithm, preconditions and
/// @throws.
template <typename DerivedA, typename DerivedB, typename DerivedQ, typename DerivedR>
RiccatiResult<typename DerivedA::Scalar> solve_dare(
    const Eigen::MatrixBase<DerivedA>& A_in, const Eigen::MatrixBase<DerivedB>& B_in,
    const Eigen::MatrixBase<DerivedQ>& Q_in, const Eigen::MatrixBase<DerivedR>& R_in,
    const RiccatiOptions<typename DerivedA::Scalar>& options = {}) {
  using Scalar = typename DerivedA::Scalar;
  static_assert(!Eigen::NumTraits<Scalar>::IsComplex, "solve_dare: real Scalar only");
  return riccati_detail::solve_dare<Scalar>(A_in, B_in, Q_in, R_in, options);
}

/// Continuous algebraic Riccati equation. See the header comment for the
/// equation, algorithm, preconditions and @throws.
template <typename DerivedA, typename DerivedB, typename DerivedQ, typename DerivedR>
RiccatiResult<typename DerivedA::Scalar> solve_care(
    const Eigen::MatrixBase<DerivedA>& A_in, const Eigen::MatrixBase<DerivedB>& B_in,
    const Eigen::MatrixBase<DerivedQ>& Q_in, const Eigen::MatrixBase<DerivedR>& R_in,
    const RiccatiOptions<typename DerivedA::Scalar>& options = {}) {
  using Scalar = typename DerivedA::Scalar;
  static_assert(!Eigen::NumTraits<Scalar>::IsComplex, "solve_care: real Scalar only");
  return riccati_detail::solve_care<Scalar>(A_in, B_in, Q_in, R_in, options);
}

/// Finite-horizon discrete Riccati difference equation, Eq. (3.28)/(3.29)
/// (transposes corrected, docs/interpretations.md#riccati-transposes), backwards from P(T) = terminal:
///   K(k) = (R + B'P(k+1)B)^-1 (B'P(k+1)A + N'),
///   P(k) = Q + A'P(k+1)A - (A'P(k+1)B + N) K(k).
/// Each step: S = R + B'PB by Cholesky (S = L L'), Y = L^-1 (B'PA + N'),
/// K = L^-T Y, P = Q + A'PA - Y'Y formed on one triangle and mirrored, so P
/// stays exactly symmetric and no inverse is formed. O(T n^2 (n + m)).
/// Preconditions: as solve_dare (sizes, finite, Q PSD, R PD, Q - N R^-1 N'
/// PSD), horizon >= 1, terminal n x n finite symmetric PSD. No
/// stabilisability is needed (finite horizon).
/// @throws DimensionError, InvalidArgument as above; NumericalError if
///   R + B'PB loses positive definiteness in floating point or P overflows.
template <typename DerivedA, typename DerivedB, typename DerivedQ, typename DerivedR,
          typename DerivedT>
DreResult<typename DerivedA::Scalar> solve_dre(
    const Eigen::MatrixBase<DerivedA>& A_in, const Eigen::MatrixBase<DerivedB>& B_in,
    const Eigen::MatrixBase<DerivedQ>& Q_in, const Eigen::MatrixBase<DerivedR>& R_in, int horizon,
    const Eigen::MatrixBase<DerivedT>& terminal_in,
    const DreOptions<typename DerivedA::Scalar>& options = {}) {
  return riccati_detail::solve_dre<typename DerivedA::Scalar>(A_in, B_in, Q_in, R_in, horizon, terminal_in,
                                                             options);
}

}  // namespace linalg
}  // namespace adastab

#include "adastab/linalg/riccati_impl.hpp"  // bodies: other Scalar types instantiate implicitly
namespace adastab {
namespace linalg {
namespace riccati_detail {
extern template RiccatiResult<double> solve_dare<double>(const MatrixRef<double>&, const MatrixRef<double>&,
                                                         const MatrixRef<double>&, const MatrixRef<double>&,
                                                         const RiccatiOptions<double>&);
extern template RiccatiResult<double> solve_care<double>(const MatrixRef<double>&, const MatrixRef<double>&,
                                                         const MatrixRef<double>&, const MatrixRef<double>&,
                                                         const RiccatiOptions<double>&);
extern template DreResult<double> solve_dre<double>(const MatrixRef<double>&, const MatrixRef<double>&,
                                                    const MatrixRef<double>&, const MatrixRef<double>&, int,
                                                    const MatrixRef<double>&, const DreOptions<double>&);
}  // namespace riccati_detail
}  // namespace linalg
}  // namespace adastab
