#pragma once
// The bodies of hinf_norm and hinf_norm_discrete (linalg/hinf_norm.hpp): the
// system preparation, the frequency evaluations and the BBBS iteration.
#include "adastab/linalg/hinf_norm.hpp"

namespace adastab {
namespace linalg {
namespace detail {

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

template <typename Scalar>
HinfNormResult<Scalar> hinf_norm(const HMatrixRef<Scalar>& A, const HMatrixRef<Scalar>& B, const HMatrixRef<Scalar>& C,
                                 const HMatrixRef<Scalar>& D, const HinfNormOptions<Scalar>& options) {
  using Matrix = HMatrix<Scalar>;
  check_hinf_system(A, B, C, D);
  check_hinf_options(options);
  const PreparedSystem<Scalar> p =
      prepare_system<Scalar>(Matrix(A), Matrix(B), Matrix(C), Matrix(D), options.balance);
  Eigen::EigenSolver<Matrix> es(p.A, false);
  if (es.info() != Eigen::Success) throw NumericalError("hinf_norm: eigenvalues of A did not converge");
  const Scalar abscissa = es.eigenvalues().real().maxCoeff();
  if (!(abscissa < -options.stability_tolerance * p.A.norm())) {
    std::ostringstream msg;
    msg << "must be Hurwitz (largest real part of an eigenvalue " << abscissa
        << "): the H-infinity norm of an unstable or marginally stable system is infinite";
    throw NotWellPosedError("A", msg.str());
  }
  return bbbs<Scalar>(p, options);
}

template <typename Scalar>
HinfNormResult<Scalar> hinf_norm_discrete(const HMatrixRef<Scalar>& A, const HMatrixRef<Scalar>& B,
                                          const HMatrixRef<Scalar>& C, const HMatrixRef<Scalar>& D,
                                          const HinfNormOptions<Scalar>& options) {
  using Matrix = HMatrix<Scalar>;
  check_hinf_system(A, B, C, D);
  check_hinf_options(options);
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
  const PreparedSystem<Scalar> p = prepare_system<Scalar>(Ac, Bc, Cc, Dc, options.balance);
  HinfNormResult<Scalar> r = bbbs<Scalar>(p, options);
  r.peak_frequency = std::isinf(static_cast<double>(r.peak_frequency))
                         ? Scalar(3.14159265358979323846264338327950288L)
                         : Scalar(2) * std::atan(r.peak_frequency);
  return r;
}

}  // namespace detail
}  // namespace linalg
}  // namespace adastab
