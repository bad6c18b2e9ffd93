// adastab/linalg/hinf_norm.hpp -- the H-infinity norm of a stable LTI system
// by the Hamiltonian-eigenvalue method (the yardstick of the H-infinity
// comparator of thesis Sec. 5.2, Eqs. (5.52)-(5.53)).
//
// Quantity computed
// -----------------
//  Continuous:  G(s) = C (sI - A)^-1 B + D,  A Hurwitz,
//      ||G||_inf = sup_{w >= 0} sigma_max(G(i w)).
//  Discrete:    G(z) = C (zI - A)^-1 B + D,  rho(A) < 1,
//      ||G||_inf = sup_{theta in [0, pi]} sigma_max(G(e^{i theta})).
//  For a continuous system with input w and output z this is the L2 gain
//  sup ||z||_2 / ||w||_2 of Eq. (5.52).
//
// Algorithm (continuous)
// ----------------------
//  The two-step (level-set) iteration of Boyd & Balakrishnan, "A regularity
//  result for the singular values of a transfer matrix and a quadratically
//  convergent algorithm for computing its L-infinity norm", Systems & Control
//  Letters 15:1-7, 1990, and Bruinsma & Steinbuch, "A fast algorithm to compute
//  the H-infinity norm of a transfer function matrix", Systems & Control
//  Letters 14:287-293, 1990 (BBBS):
//   1. Lower bound gamma_lb = max(sigma_max(D), sigma_max(G(0)),
//      sigma_max(G(i w_p))) over w_p = Im(lambda) and |lambda| of the five most
//      resonant poles (largest |Im lambda / (Re lambda |lambda|)|, BB Sec. 4).
//   2. gamma = (1 + 2 tol) gamma_lb. For gamma > sigma_max(D), gamma is a
//      singular value of G(i w) iff i w is an eigenvalue of the Hamiltonian
//      (Zhou, Doyle & Glover, "Robust and Optimal Control", 1996, Lemma 4.7
//      / Corollary 4.8), with R = gamma^2 I - D'D,
//        H(gamma) = [ A + B R^-1 D'C              B R^-1 B'              ]
//                   [ -C'(I + D R^-1 D')C         -(A + B R^-1 D'C)'     ].
//      No eigenvalue on the imaginary axis: ||G|| < gamma, stop: the norm lies
//      in [gamma_lb, gamma]. Otherwise, with the imaginary eigenvalues
//      i w_1 < ... < i w_k (w >= 0), sigma_max is evaluated at every w_j and
//      every midpoint (w_j + w_{j+1}) / 2 (BBBS evaluate the midpoints only;
//      the w_j themselves guarantee progress: sigma_max(G(i w_j)) >= gamma >
//      gamma_lb for a genuine imaginary eigenvalue), gamma_lb = the largest
//      value, and step 2 repeats. Convergence is quadratic (Boyd-Balakrishnan).
//  Imaginary-axis test: an eigenvalue computed by the (unstructured) real
//  Schur form has a real part of order eps ||H|| (eps^(1/2) ||H|| near a double
//  eigenvalue, which is where the iteration ends), so an eigenvalue counts as
//  imaginary when |Re lambda| <= imaginary_tolerance * ||H||_F (default 1e-6).
//  The test is deliberately liberal: a spurious candidate only costs a
//  frequency evaluation. If the evaluations at all candidates do not raise
//  gamma_lb, the candidates were spurious and the iteration stops (converged:
//  a genuine one would have raised it by the factor 1 + 2 tol).
//  Scaling: the norm is invariant under a state similarity, so the state is
//  first balanced (Osborne's iteration with powers of two on [A, B; C, 0],
//  the scaling of LAPACK's gebal / MATLAB's ssbal), and B, C are scaled by
//  powers of two to the 1-norm of A (undone exactly at the end). This keeps
//  structural models with physical units (forces ~1e6 N, stiffnesses ~1e9)
//  within the range where the eigenvalue test is meaningful.
//  Each frequency evaluation is an LU factorisation of i w I - A (O(n^3));
//  each step an eigenvalue decomposition of the 2n x 2n Hamiltonian.
//
// Algorithm (discrete)
// --------------------
//  The bilinear map z = (1 + s) / (1 - s) takes the unit circle onto the
//  imaginary axis (theta = 2 atan(w)) and the inside of the disc onto the left
//  half plane; with M = (I + A)^-1 (exists since rho(A) < 1):
//      Ac = M (A - I), Bc = sqrt(2) M B, Cc = sqrt(2) C M, Dc = D - C M B,
//  and G_d(e^{i theta}) = G_c(i tan(theta / 2)), so the norms are equal.
//  peak_frequency is theta in rad/sample (pi for the Nyquist frequency).
//
// Preconditions (checked; argument names as in the signatures)
// ------------------------------------------------------------
//  A square, non-empty; B n x m; C p x n; D p x m (DimensionError); all
//  entries finite (InvalidArgument); A Hurwitz: max Re lambda(A) <
//  -stability_tolerance * ||A_bal||_F (continuous), resp. rho(A) <
//  1 - stability_tolerance (discrete) -- otherwise the norm is infinite
//  (NotWellPosedError naming "A"); options: relative_tolerance and
//  imaginary_tolerance in (0, 1), stability_tolerance in [0, 1),
//  max_iterations >= 1 (InvalidArgument naming the option).
// @throws adastab::DimensionError, adastab::InvalidArgument,
//         adastab::NotWellPosedError as above; adastab::NumericalError when an
//         eigenvalue decomposition fails or a frequency response is not finite.
// Reaching max_iterations is not an exception: converged = false reports it
// (norm is then a valid lower bound, upper_bound is +inf).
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
#include "adastab/linalg/balance.hpp"

namespace adastab {
namespace linalg {

template <typename Scalar>
struct HinfNormOptions {
  /// Stop when the certified bracket satisfies upper_bound <= (1 + 2 tol) norm.
  Scalar relative_tolerance = Scalar(1e-6);
  /// Cap on the Hamiltonian eigenvalue steps (step 2 of the header).
  int max_iterations = 50;
  /// An eigenvalue of H counts as imaginary when |Re| <= this * ||H||_F.
  Scalar imaginary_tolerance = Scalar(1e-6);
  /// Stability margin (continuous: relative to ||A_bal||_F; discrete: on rho).
  Scalar stability_tolerance = Scalar(100) * std::numeric_limits<Scalar>::epsilon();
  /// Balance the state and scale B, C before the iteration (see header).
  bool balance = true;
};

template <typename Scalar>
struct HinfNormResult {
  /// sigma_max(G) at peak_frequency: a lower bound of the norm, attained.
  Scalar norm = 0;
  /// Certified upper bound (no imaginary Hamiltonian eigenvalue at this level);
  /// +inf when not converged.
  Scalar upper_bound = std::numeric_limits<Scalar>::infinity();
  /// Frequency of the peak: rad/s (continuous; +inf if the sup is sigma_max(D)
  /// at infinite frequency), rad/sample in [0, pi] (discrete).
  Scalar peak_frequency = 0;
  /// Hamiltonian eigenvalue steps performed.
  int iterations = 0;
  bool converged = false;
};

namespace detail {

template <typename Scalar>
using HMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
template <typename Scalar>
using HVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

// Balancing lives in linalg/balance.hpp (zoh uses it too); the old names stay.
using ::adastab::linalg::balance_state;
using ::adastab::linalg::pow2_near;

template <typename Scalar>
using HMatrixRef = Eigen::Ref<const HMatrix<Scalar>>;

// The Scalar-typed computations behind hinf_norm() and hinf_norm_discrete()
// below, argument checks included (bodies in linalg/hinf_norm_impl.hpp, double
// compiled in src/linalg/hinf_norm.cpp).
template <typename Scalar>
HinfNormResult<Scalar> hinf_norm(const HMatrixRef<Scalar>& A, const HMatrixRef<Scalar>& B, const HMatrixRef<Scalar>& C,
                                 const HMatrixRef<Scalar>& D, const HinfNormOptions<Scalar>& options);
template <typename Scalar>
HinfNormResult<Scalar> hinf_norm_discrete(const HMatrixRef<Scalar>& A, const HMatrixRef<Scalar>& B,
                                          const HMatrixRef<Scalar>& C, const HMatrixRef<Scalar>& D,
                                          const HinfNormOptions<Scalar>& options);

}  // namespace detail

/// H-infinity norm of the stable continuous system (A, B, C, D) (BBBS
/// level-set iteration, see the header comment).
/// @throws DimensionError, InvalidArgument, NotWellPosedError (A not Hurwitz),
///         NumericalError.
template <typename DA, typename DB, typename DC, typename DD>
HinfNormResult<typename DA::Scalar> hinf_norm(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                                              const Eigen::MatrixBase<DC>& C, const Eigen::MatrixBase<DD>& D,
                                              const HinfNormOptions<typename DA::Scalar>& options = {}) {
  using Scalar = typename DA::Scalar;
  static_assert(std::is_same<Scalar, typename DB::Scalar>::value && std::is_same<Scalar, typename DC::Scalar>::value &&
                    std::is_same<Scalar, typename DD::Scalar>::value,
                "hinf_norm: A, B, C, D must have the same Scalar type");
  return detail::hinf_norm<Scalar>(A, B, C, D, options);
}

/// H-infinity norm of the stable discrete system (A, B, C, D), rho(A) < 1,
/// through the bilinear map to the continuous case (see the header comment);
/// peak_frequency in rad/sample. @throws as hinf_norm().
template <typename DA, typename DB, typename DC, typename DD>
HinfNormResult<typename DA::Scalar> hinf_norm_discrete(const Eigen::MatrixBase<DA>& A,
                                                       const Eigen::MatrixBase<DB>& B,
                                                       const Eigen::MatrixBase<DC>& C,
                                                       const Eigen::MatrixBase<DD>& D,
                                                       const HinfNormOptions<typename DA::Scalar>& options = {}) {
  using Scalar = typename DA::Scalar;
  static_assert(std::is_same<Scalar, typename DB::Scalar>::value && std::is_same<Scalar, typename DC::Scalar>::value &&
                    std::is_same<Scalar, typename DD::Scalar>::value,
                "hinf_norm_discrete: A, B, C, D must have the same Scalar type");
  return detail::hinf_norm_discrete<Scalar>(A, B, C, D, options);
}

}  // namespace linalg
}  // namespace adastab

#include "adastab/linalg/hinf_norm_impl.hpp"  // bodies: other Scalar types instantiate implicitly
namespace adastab {
namespace linalg {
namespace detail {
extern template HinfNormResult<double> hinf_norm<double>(const HMatrixRef<double>&, const HMatrixRef<double>&,
                                                         const HMatrixRef<double>&, const HMatrixRef<double>&,
                                                         const HinfNormOptions<double>&);
extern template HinfNormResult<double> hinf_norm_discrete<double>(const HMatrixRef<double>&,
                                                                  const HMatrixRef<double>&,
                                                                  const HMatrixRef<double>&,
                                                                  const HMatrixRef<double>&,
                                                                  const HinfNormOptions<double>&);
}  // namespace detail
}  // namespace linalg
}  // namespace adastab
