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

/// 1-norm (max column sum), 0 for an empty matrix.
template <typename Scalar>
Scalar norm1(const HMatrix<Scalar>& M) {
  if (M.size() == 0) return Scalar(0);
  return M.cwiseAbs().colwise().sum().maxCoeff();
}

/// A system prepared for frequency evaluation: balanced and I/O-scaled copy;
/// sigma values of the prepared system times `gain` are those of the original.
template <typename Scalar>
struct PreparedSystem {
  HMatrix<Scalar> A, B, C, D;
  Scalar gain = 1;
};

template <typename Scalar>
PreparedSystem<Scalar> prepare_system(const HMatrix<Scalar>& A, const HMatrix<Scalar>& B,
                                      const HMatrix<Scalar>& C, const HMatrix<Scalar>& D, bool balance) {
  PreparedSystem<Scalar> s;
  s.A = A;
  s.B = B;
  s.C = C;
  s.D = D;
  if (!balance) return s;
  // I/O scaling to the size of A (so that B, C do not dominate the
  // balancing), Osborne balancing of the state, I/O scaling again.
  const auto io_scale = [&s]() {
    const Scalar na = norm1<Scalar>(s.A);
    const Scalar target = na > Scalar(0) ? na : Scalar(1);
    const Scalar nb = norm1<Scalar>(s.B), nc = norm1<Scalar>(s.C);
    const Scalar sb = nb > Scalar(0) ? pow2_near(target / nb) : Scalar(1);
    const Scalar sc = nc > Scalar(0) ? pow2_near(target / nc) : Scalar(1);
    s.B *= sb;
    s.C *= sc;
    s.D *= sb * sc;
    s.gain /= sb * sc;
  };
  io_scale();
  const HVector<Scalar> d = balance_state<Scalar>(s.A, s.B, s.C);
  s.A = d.cwiseInverse().asDiagonal() * s.A * d.asDiagonal();
  s.B = d.cwiseInverse().asDiagonal() * s.B;
  s.C = s.C * d.asDiagonal();
  io_scale();
  return s;
}

/// sigma_max(C (s I - A)^-1 B + D) at a complex point s.
template <typename Scalar>
Scalar sigma_max_at(const PreparedSystem<Scalar>& p, std::complex<Scalar> s) {
  using Complex = std::complex<Scalar>;
  using CMatrix = Eigen::Matrix<Complex, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::Index n = p.A.rows();
  if (p.B.cols() == 0 || p.C.rows() == 0) return Scalar(0);
  CMatrix M = -p.A.template cast<Complex>();
  M.diagonal().array() += s;
  const CMatrix X = Eigen::PartialPivLU<CMatrix>(M).solve(p.B.template cast<Complex>());
  CMatrix G = p.C.template cast<Complex>() * X;
  G += p.D.template cast<Complex>();
  if (!G.allFinite()) {
    std::ostringstream msg;
    msg << "hinf_norm: frequency response not finite at s = " << s << " (n = " << n << ")";
    throw NumericalError(msg.str());
  }
  Eigen::JacobiSVD<CMatrix> svd(G);
  return svd.singularValues().size() > 0 ? svd.singularValues()(0) : Scalar(0);
}

template <typename Scalar>
Scalar sigma_max_dc(const HMatrix<Scalar>& D) {
  if (D.size() == 0) return Scalar(0);
  Eigen::JacobiSVD<HMatrix<Scalar>> svd(D);
  return svd.singularValues()(0);
}

template <typename Scalar>
void check_hinf_options(const HinfNormOptions<Scalar>& o) {
  const auto in01 = [](Scalar v) { return std::isfinite(static_cast<double>(v)) && v > Scalar(0) && v < Scalar(1); };
  if (!in01(o.relative_tolerance)) throw InvalidArgument("options.relative_tolerance", "must be in (0, 1)");
  if (!in01(o.imaginary_tolerance)) throw InvalidArgument("options.imaginary_tolerance", "must be in (0, 1)");
  if (!(std::isfinite(static_cast<double>(o.stability_tolerance)) && o.stability_tolerance >= Scalar(0) &&
        o.stability_tolerance < Scalar(1)))
    throw InvalidArgument("options.stability_tolerance", "must be in [0, 1)");
  if (o.max_iterations < 1) throw InvalidArgument("options.max_iterations", "must be >= 1");
}

template <typename DA, typename DB, typename DC, typename DD>
void check_hinf_system(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                       const Eigen::MatrixBase<DC>& C, const Eigen::MatrixBase<DD>& D) {
  require_square("A", A);
  const Eigen::Index n = A.rows();
  if (B.rows() != n) require_size("B", B, n, B.cols());
  if (C.cols() != n) require_size("C", C, C.rows(), n);
  require_size("D", D, C.rows(), B.cols());
  require_finite("A", A);
  require_finite("B", B);
  require_finite("C", C);
  require_finite("D", D);
}

/// BBBS on a prepared continuous system whose A is known to be Hurwitz.
template <typename Scalar>
HinfNormResult<Scalar> bbbs(const PreparedSystem<Scalar>& p, const HinfNormOptions<Scalar>& o) {
  using Complex = std::complex<Scalar>;
  using Matrix = HMatrix<Scalar>;
  const Eigen::Index n = p.A.rows(), m = p.B.cols(), q = p.C.rows();
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  HinfNormResult<Scalar> r;
  if (m == 0 || q == 0) {
    r.norm = 0;
    r.upper_bound = 0;
    r.converged = true;
    return r;
  }

  // Step 1: lower bound from D, G(0) and the most resonant poles.
  Scalar glb = sigma_max_dc<Scalar>(p.D);
  Scalar wpeak = inf;
  const auto probe = [&](Scalar w) {
    const Scalar s = sigma_max_at<Scalar>(p, Complex(Scalar(0), w));
    if (s > glb) {
      glb = s;
      wpeak = w;
    }
  };
  probe(Scalar(0));
  Eigen::EigenSolver<Matrix> es(p.A, false);
  if (es.info() != Eigen::Success) throw NumericalError("hinf_norm: eigenvalues of A did not converge");
  const auto& poles = es.eigenvalues();
  {
    std::vector<std::pair<Scalar, Eigen::Index>> resonance;
    for (Eigen::Index i = 0; i < poles.size(); ++i) {
      const Scalar mag = std::abs(poles(i));
      if (!(mag > Scalar(0))) continue;
      const Scalar re = std::abs(poles(i).real());
      resonance.emplace_back(std::abs(poles(i).imag()) / (std::max(re, std::numeric_limits<Scalar>::min()) * mag), i);
    }
    std::sort(resonance.begin(), resonance.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    const std::size_t k = std::min<std::size_t>(5, resonance.size());
    for (std::size_t j = 0; j < k; ++j) {
      const Complex l = poles(resonance[j].second);
      probe(std::abs(l.imag()));
      probe(std::abs(l));
    }
  }
  if (!(glb > Scalar(0))) {
    // G vanishes at every probe: either G == 0 (all Markov parameters zero) or
    // it vanishes at isolated points only, which a logarithmic grid resolves.
    Matrix Ak = Matrix::Identity(n, n);
    bool zero = true;
    Scalar an = p.A.norm();
    Scalar scale = Scalar(1);
    for (Eigen::Index k = 0; k < n && zero; ++k) {
      const Scalar mk = (p.C * Ak * p.B).norm();
      if (mk > Scalar(1000) * std::numeric_limits<Scalar>::epsilon() * p.C.norm() * p.B.norm() * scale) zero = false;
      Ak = (p.A * Ak).eval();
      scale *= std::max(an, Scalar(1));
    }
    if (zero) {
      r.norm = 0;
      r.upper_bound = 0;
      r.peak_frequency = 0;
      r.converged = true;
      return r;
    }
    Scalar wmin = inf, wmax = 0;
    for (Eigen::Index i = 0; i < poles.size(); ++i) {
      const Scalar mag = std::abs(poles(i));
      wmin = std::min(wmin, mag);
      wmax = std::max(wmax, mag);
    }
    for (int j = 0; j <= 60; ++j)
      probe(wmin / Scalar(10) * std::pow(Scalar(100) * wmax / wmin, Scalar(j) / Scalar(60)));
    if (!(glb > Scalar(0))) throw NumericalError("hinf_norm: transfer function is nonzero but vanishes on a frequency grid");
  }

  // Step 2: level-set iteration.
  const Matrix DtD = p.D.transpose() * p.D;
  for (int it = 1; it <= o.max_iterations; ++it) {
    r.iterations = it;
    const Scalar gamma = (Scalar(1) + Scalar(2) * o.relative_tolerance) * glb;
    Matrix R = -DtD;
    R.diagonal().array() += gamma * gamma;
    Eigen::LLT<Matrix> llt(R);
    if (llt.info() != Eigen::Success) throw NumericalError("hinf_norm: gamma^2 I - D'D not positive definite");
    const Matrix RiDtC = llt.solve(Matrix(p.D.transpose() * p.C));
    const Matrix RiBt = llt.solve(Matrix(p.B.transpose()));
    Matrix H(2 * n, 2 * n);
    const Matrix Ah = p.A + p.B * RiDtC;
    H.topLeftCorner(n, n) = Ah;
    H.topRightCorner(n, n) = p.B * RiBt;
    Matrix W = Matrix::Identity(q, q) + p.D * llt.solve(Matrix(p.D.transpose()));
    H.bottomLeftCorner(n, n) = -(p.C.transpose() * W * p.C);
    H.bottomRightCorner(n, n) = -Ah.transpose();
    Eigen::EigenSolver<Matrix> eh(H, false);
    if (eh.info() != Eigen::Success) throw NumericalError("hinf_norm: Hamiltonian eigenvalues did not converge", -1.0, it);
    const Scalar tol_re = o.imaginary_tolerance * H.norm();
    std::vector<Scalar> w;
    for (Eigen::Index i = 0; i < eh.eigenvalues().size(); ++i) {
      const Complex l = eh.eigenvalues()(i);
      if (std::abs(l.real()) <= tol_re) w.push_back(std::abs(l.imag()));
    }
    if (w.empty()) {
      r.norm = glb * p.gain;
      r.upper_bound = gamma * p.gain;
      r.peak_frequency = wpeak;
      r.converged = true;
      return r;
    }
    std::sort(w.begin(), w.end());
    const Scalar before = glb;
    for (std::size_t j = 0; j < w.size(); ++j) {
      probe(w[j]);
      if (j + 1 < w.size()) probe((w[j] + w[j + 1]) / Scalar(2));
    }
    if (!(glb > before * (Scalar(1) + Scalar(4) * std::numeric_limits<Scalar>::epsilon()))) {
      // Spurious candidates only (a genuine one raises glb to >= gamma).
      r.norm = glb * p.gain;
      r.upper_bound = gamma * p.gain;
      r.peak_frequency = wpeak;
      r.converged = true;
      return r;
    }
  }
  r.norm = glb * p.gain;
  r.upper_bound = inf;
  r.peak_frequency = wpeak;
  r.converged = false;
  return r;
}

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
  using Matrix = detail::HMatrix<Scalar>;
  static_assert(std::is_same<Scalar, typename DB::Scalar>::value && std::is_same<Scalar, typename DC::Scalar>::value &&
                    std::is_same<Scalar, typename DD::Scalar>::value,
                "hinf_norm: A, B, C, D must have the same Scalar type");
  detail::check_hinf_system(A, B, C, D);
  detail::check_hinf_options(options);
  const detail::PreparedSystem<Scalar> p =
      detail::prepare_system<Scalar>(Matrix(A), Matrix(B), Matrix(C), Matrix(D), options.balance);
  Eigen::EigenSolver<Matrix> es(p.A, false);
  if (es.info() != Eigen::Success) throw NumericalError("hinf_norm: eigenvalues of A did not converge");
  const Scalar abscissa = es.eigenvalues().real().maxCoeff();
  if (!(abscissa < -options.stability_tolerance * p.A.norm())) {
    std::ostringstream msg;
    msg << "must be Hurwitz (largest real part of an eigenvalue " << abscissa
        << "): the H-infinity norm of an unstable or marginally stable system is infinite";
    throw NotWellPosedError("A", msg.str());
  }
  return detail::bbbs<Scalar>(p, options);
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
  using Matrix = detail::HMatrix<Scalar>;
  static_assert(std::is_same<Scalar, typename DB::Scalar>::value && std::is_same<Scalar, typename DC::Scalar>::value &&
                    std::is_same<Scalar, typename DD::Scalar>::value,
                "hinf_norm_discrete: A, B, C, D must have the same Scalar type");
  detail::check_hinf_system(A, B, C, D);
  detail::check_hinf_options(options);
  const Matrix Ad = A;
  Eigen::EigenSolver<Matrix> es(Ad, false);
  if (es.info() != Eigen::Success) throw NumericalError("hinf_norm_discrete: eigenvalues of A did not converge");
  const Scalar rho = es.eigenvalues().cwiseAbs().maxCoeff();
  if (!(rho < Scalar(1) - options.stability_tolerance)) {
    std::ostringstream msg;
    msg << "must be Schur stable (spectral radius " << rho
        << "): the H-infinity norm of an unstable or marginally stable system is infinite";
    throw NotWellPosedError("A", msg.str());
  }
  Matrix IpA = Ad;
  IpA.diagonal().array() += Scalar(1);
  const Eigen::PartialPivLU<Matrix> lu(IpA);
  Matrix AmI = Ad;
  AmI.diagonal().array() -= Scalar(1);
  const Matrix Ac = lu.solve(AmI);
  const Matrix MB = lu.solve(Matrix(B));
  const Matrix CM = Eigen::PartialPivLU<Matrix>(Matrix(IpA.transpose())).solve(Matrix(C.transpose())).transpose();
  const Scalar s2 = std::sqrt(Scalar(2));
  const Matrix Bc = s2 * MB, Cc = s2 * CM;
  const Matrix Dc = Matrix(D) - Matrix(C) * MB;
  const detail::PreparedSystem<Scalar> p = detail::prepare_system<Scalar>(Ac, Bc, Cc, Dc, options.balance);
  HinfNormResult<Scalar> r = detail::bbbs<Scalar>(p, options);
  r.peak_frequency = std::isinf(static_cast<double>(r.peak_frequency))
                         ? Scalar(3.14159265358979323846264338327950288L)
                         : Scalar(2) * std::atan(r.peak_frequency);
  return r;
}

}  // namespace linalg
}  // namespace adastab
