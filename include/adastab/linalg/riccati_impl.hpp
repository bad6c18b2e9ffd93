#pragma once
// The bodies of solve_dare, solve_care and solve_dre (linalg/riccati.hpp): the
// doubling kernel, the residuals, the Newton refinement and their helpers.
#include "adastab/linalg/riccati.hpp"

namespace adastab {
namespace linalg {
namespace riccati_detail {


template <typename Scalar>
std::string fmt(Scalar v) {
  std::ostringstream s;
  s.precision(3);
  s << static_cast<long double>(v);
  return s.str();
}

/// Copies the lower triangle onto the upper one (the symmetric updates are
/// formed on the lower triangle only).
template <typename Scalar>
void mirror_lower(RMatrix<Scalar>& M) {
  const Eigen::Index n = M.rows();
  for (Eigen::Index j = 0; j + 1 < n; ++j)
    M.row(j).tail(n - j - 1) = M.col(j).tail(n - j - 1).transpose();
}

template <typename Scalar>
void symmetrize(RMatrix<Scalar>& M) {
  const Eigen::Index n = M.rows();
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j + 1; i < n; ++i) {
      const Scalar v = (M(i, j) + M(j, i)) / Scalar(2);
      M(i, j) = v;
      M(j, i) = v;
    }
}

/// Checks shared by the algebraic solvers and the DRE; returns N (zero-filled
/// when empty).
template <typename Scalar>
RMatrix<Scalar> validate_lq(const RMatrix<Scalar>& A, const RMatrix<Scalar>& B,
                            const RMatrix<Scalar>& Q, const RMatrix<Scalar>& R,
                            const RMatrix<Scalar>& N) {
  require_square("A", A);
  const Eigen::Index n = A.rows();
  if (B.rows() != n || B.cols() < 1)
    throw DimensionError("B", "must be " + adastab::detail::dims(n, B.cols() < 1 ? 1 : B.cols()) +
                                  " with at least one column (is " +
                                  adastab::detail::dims(B.rows(), B.cols()) + ")");
  const Eigen::Index m = B.cols();
  require_size("Q", Q, n, n);
  require_size("R", R, m, m);
  if (N.size() != 0) require_size("options.N", N, n, m);
  require_finite("A", A);
  require_finite("B", B);
  require_finite("Q", Q);
  require_finite("R", R);
  require_finite("options.N", N);
  require_positive_semidefinite("Q", Q);
  require_positive_definite("R", R);
  return N.size() != 0 ? N : RMatrix<Scalar>::Zero(n, m);
}

template <typename Scalar>
void validate_options(const RiccatiOptions<Scalar>& o) {
  const Scalar t = o.residual_tolerance;
  if (!(std::isfinite(static_cast<long double>(t)) && t > Scalar(0)))
    throw InvalidArgument("options.residual_tolerance", "must be finite and > 0");
  if (!(o.max_forward_error > Scalar(0)))
    throw InvalidArgument("options.max_forward_error", "must be > 0 (+inf: no conditioning check)");
  if (o.max_iterations < 1) throw InvalidArgument("options.max_iterations", "must be >= 1");
  if (o.max_refinement_steps < 0)
    throw InvalidArgument("options.max_refinement_steps", "must be >= 0");
}

/// The LQ data with the cross term removed: A_ = A - B R^-1 N',
/// Q_ = Q - N R^-1 N', G = B R^-1 B', all through the Cholesky factor of R.
template <typename Scalar>
struct ReducedLq {
  RMatrix<Scalar> A, G, Q;
};

template <typename Scalar>
ReducedLq<Scalar> reduce_cross_term(const RMatrix<Scalar>& A, const RMatrix<Scalar>& B,
                                    const RMatrix<Scalar>& Q, const Eigen::LLT<RMatrix<Scalar>>& Rl,
                                    const RMatrix<Scalar>& N, bool has_N) {
  ReducedLq<Scalar> r;
  const RMatrix<Scalar> LiBt = Rl.matrixL().solve(B.transpose());  // L^-1 B'
  r.G.noalias() = LiBt.transpose() * LiBt;
  symmetrize(r.G);
  if (!has_N) {
    r.A = A;
    r.Q = Q;
    symmetrize(r.Q);
    return r;
  }
  const RMatrix<Scalar> LiNt = Rl.matrixL().solve(N.transpose());  // L^-1 N'
  r.A = A;
  r.A.noalias() -= LiBt.transpose() * LiNt;  // B L^-T L^-1 N' = B R^-1 N'
  r.Q = Q;
  r.Q.noalias() -= LiNt.transpose() * LiNt;
  symmetrize(r.Q);
  // The cost must stay convex: [Q N; N' R] >= 0  <=>  Q - N R^-1 N' >= 0.
  try {
    require_positive_semidefinite("options.N", r.Q);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument("options.N", std::string("must keep Q - N R^-1 N' positive semidefinite (") +
                                           e.what() + ")");
  }
  return r;
}

/// Q^{1/2} (as a full-rank-or-not square factor C with C'C = Q) for the
/// detectability test: ker C = ker Q, but the rank decision is made on the
/// square root, as in the definition "(A, Q^{1/2}) detectable".
template <typename Scalar>
RMatrix<Scalar> psd_sqrt(const RMatrix<Scalar>& Q) {
  Eigen::SelfAdjointEigenSolver<RMatrix<Scalar>> es(Q);
  if (es.info() != Eigen::Success) throw NumericalError("eigen-decomposition of Q did not converge");
  const auto d = es.eigenvalues().cwiseMax(Scalar(0)).cwiseSqrt();
  return d.asDiagonal() * es.eigenvectors().transpose();
}

template <typename Scalar>
void check_well_posed(const RMatrix<Scalar>& A, const RMatrix<Scalar>& B, const RMatrix<Scalar>& Q,
                      TimeDomain domain, bool shifted) {
  const std::string tail = shifted ? " for the shifted pair (alpha A, alpha B)" : "";
  const std::string where = domain == TimeDomain::Discrete ? "|lambda| >= 1" : "Re lambda >= 0";
  if (!is_stabilizable(A, B, domain))
    throw NotWellPosedError("(A, B)", "must be stabilisable" + tail + " (a mode with " + where +
                                          " is uncontrollable within tolerance; with N, A - B R^-1 N' is tested)");
  if (!is_detectable(A, psd_sqrt<Scalar>(Q), domain))
    throw NotWellPosedError("(A, Q)", "must be detectable" + tail + " ((A, Q^1/2) has a mode with " +
                                          where + " that Q does not see; with N, (A - B R^-1 N', Q - N R^-1 N') is tested)");
}

/// Result of a residual evaluation.
template <typename Scalar>
struct ResidualEval {
  RMatrix<Scalar> Res;  ///< residual matrix (symmetric)
  RMatrix<Scalar> K;    ///< gain of P
  Scalar relative = std::numeric_limits<Scalar>::infinity();
  Scalar scale = Scalar(0);  ///< the denominator of `relative`
};

/// Step 6 of riccati.hpp: max(relative, eps) * scale / (sep_est ||P||_F), with
/// sep_est = min |lambda_i + lambda_j| (continuous) or min |1 - lambda_i
/// lambda_j| (discrete) over the closed-loop eigenvalues.
template <typename Scalar>
Scalar forward_error_estimate(const Eigen::Matrix<std::complex<Scalar>, Eigen::Dynamic, 1>& eig, bool continuous,
                              const ResidualEval<Scalar>& ev, const RMatrix<Scalar>& P) {
  using std::abs;
  Scalar sep = std::numeric_limits<Scalar>::infinity();
  const Eigen::Index n = eig.size();
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i; j < n; ++j)
      sep = std::min(sep, continuous ? abs(eig(i) + eig(j)) : abs(Scalar(1) - eig(i) * eig(j)));
  const Scalar Pn = P.norm();
  if (!(Pn > Scalar(0))) return Scalar(0);  // P = 0 (Q = 0): exact
  const Scalar floor = std::max(ev.relative, std::numeric_limits<Scalar>::epsilon());
  if (!(sep > Scalar(0))) return std::numeric_limits<Scalar>::infinity();
  return floor * ev.scale / (sep * Pn);
}

/// DARE residual of the (shifted) data, with the cross term.
template <typename Scalar>
ResidualEval<Scalar> dare_residual(const RMatrix<Scalar>& A, const RMatrix<Scalar>& B,
                                   const RMatrix<Scalar>& Q, const RMatrix<Scalar>& R,
                                   const RMatrix<Scalar>& N, const RMatrix<Scalar>& P) {
  ResidualEval<Scalar> e;
  const RMatrix<Scalar> PA = P * A;
  const RMatrix<Scalar> PB = P * B;
  RMatrix<Scalar> S = R;
  S.noalias() += B.transpose() * PB;
  RMatrix<Scalar> T = N.transpose();
  T.noalias() += PB.transpose() * A;  // B'PA + N'
  Eigen::LLT<RMatrix<Scalar>> Sl(S);
  if (Sl.info() != Eigen::Success) return e;  // P far from PSD: residual infinite
  e.K = Sl.solve(T);
  RMatrix<Scalar> AtPA(A.rows(), A.cols());
  AtPA.noalias() = A.transpose() * PA;
  RMatrix<Scalar> M(A.rows(), A.cols());
  M.noalias() = T.transpose() * e.K;
  e.Res = Q + AtPA - P - M;
  symmetrize(e.Res);
  const Scalar denom = Q.norm() + AtPA.norm() + P.norm() + M.norm();
  e.scale = denom;
  const Scalar num = e.Res.norm();
  e.relative = denom > Scalar(0) ? num / denom : num;
  if (!std::isfinite(static_cast<long double>(e.relative)))
    e.relative = std::numeric_limits<Scalar>::infinity();
  return e;
}

/// CARE residual, with the cross term; Rl is the Cholesky factor of R.
template <typename Scalar>
ResidualEval<Scalar> care_residual(const RMatrix<Scalar>& A, const RMatrix<Scalar>& B,
                                   const RMatrix<Scalar>& Q, const Eigen::LLT<RMatrix<Scalar>>& Rl,
                                   const RMatrix<Scalar>& N, const RMatrix<Scalar>& P) {
  ResidualEval<Scalar> e;
  const RMatrix<Scalar> PA = P * A;
  RMatrix<Scalar> T = N.transpose();
  T.noalias() += B.transpose() * P;  // B'P + N'
  e.K = Rl.solve(T);
  RMatrix<Scalar> M(A.rows(), A.cols());
  M.noalias() = T.transpose() * e.K;
  e.Res = Q + PA + PA.transpose() - M;
  symmetrize(e.Res);
  const Scalar denom = Q.norm() + Scalar(2) * PA.norm() + M.norm();
  e.scale = denom;
  const Scalar num = e.Res.norm();
  e.relative = denom > Scalar(0) ? num / denom : num;
  if (!std::isfinite(static_cast<long double>(e.relative)))
    e.relative = std::numeric_limits<Scalar>::infinity();
  return e;
}

/// Structure-preserving doubling on (A, G, H) (in place: on return H holds the
/// solution). `residual_of(H)` evaluates the residual of the original
/// equation; it is called only once the iteration has (nearly) converged.
/// Returns the number of steps.
template <typename Scalar, typename ResidualFn>
int structured_doubling(RMatrix<Scalar>& Ak, RMatrix<Scalar>& Gk, RMatrix<Scalar>& Hk,
                        int max_iterations, Scalar tolerance, ResidualFn&& residual_of,
                        ResidualEval<Scalar>& final_eval, const char* who) {
  using std::sqrt;
  const Eigen::Index n = Ak.rows();
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  const Scalar change_floor = Scalar(n) * eps;
  const Scalar near = sqrt(eps);
  RMatrix<Scalar> W(n, n), rhs(n, 2 * n), X(n, 2 * n), T(n, n), D(n, n), Anew(n, n);
  Eigen::PartialPivLU<RMatrix<Scalar>> lu(n);
  Scalar delta = std::numeric_limits<Scalar>::infinity();
  for (int k = 1; k <= max_iterations; ++k) {
    W.setIdentity();
    W.noalias() += Gk * Hk;
    lu.compute(W);
    rhs.leftCols(n) = Ak;
    rhs.rightCols(n) = Gk;
    X.noalias() = lu.solve(rhs);  // [W^-1 A_k, W^-1 G_k]
    // G_{k+1} = G_k + A_k (W^-1 G_k) A_k'   (W^-1 G_k is symmetric)
    T.noalias() = Ak * X.rightCols(n);
    Gk.template triangularView<Eigen::Lower>() += T * Ak.transpose();
    mirror_lower(Gk);
    // H_{k+1} = H_k + A_k' H_k W^-1 A_k     (H_k W^-1 is symmetric)
    T.noalias() = Hk * X.leftCols(n);
    D.template triangularView<Eigen::Lower>() = Ak.transpose() * T;
    mirror_lower(D);
    Hk += D;
    Anew.noalias() = Ak * X.leftCols(n);
    Ak.swap(Anew);
    const Scalar hn = Hk.norm();
    const Scalar dn = D.norm();
    if (!std::isfinite(static_cast<long double>(hn)) ||
        !std::isfinite(static_cast<long double>(Gk.norm())) ||
        !std::isfinite(static_cast<long double>(Ak.norm())))
      throw NumericalError(std::string(who) + ": doubling iteration broke down (non-finite iterate)",
                           -1.0, k);
    delta = hn > Scalar(0) ? dn / hn : dn;
    if (delta <= near) {
      final_eval = residual_of(Hk);
      if (final_eval.relative <= tolerance || delta <= change_floor) return k;
    }
  }
  final_eval = residual_of(Hk);
  throw NumericalError(std::string(who) + ": doubling did not converge within max_iterations = " +
                           std::to_string(max_iterations) + " (last relative change " +
                           fmt(delta) + ")",
                       static_cast<double>(final_eval.relative), max_iterations);
}

template <typename Scalar>
typename RiccatiResult<Scalar>::ComplexVector eigenvalues_of(const RMatrix<Scalar>& M,
                                                             const char* who) {
  Eigen::EigenSolver<RMatrix<Scalar>> es(M, /*computeEigenvectors=*/false);
  if (es.info() != Eigen::Success)
    throw NumericalError(std::string(who) + ": closed-loop eigenvalue computation did not converge");
  return es.eigenvalues();
}

/// Cayley shift for the CARE: minimises the largest contraction
/// |(mu + g)/(mu - g)| over the open-loop eigenvalues mu of A reflected into
/// the left half plane (a proxy for the closed-loop ones) on a log grid.
template <typename Scalar>
Scalar cayley_shift(const RMatrix<Scalar>& A, const RMatrix<Scalar>& G, const RMatrix<Scalar>& Q) {
  using std::abs;
  using std::log;
  using std::exp;
  const Eigen::Index n = A.rows();
  Eigen::EigenSolver<RMatrix<Scalar>> es(A, false);
  std::vector<std::complex<Scalar>> mu;
  Scalar lo = std::numeric_limits<Scalar>::infinity(), hi = Scalar(0);
  if (es.info() == Eigen::Success) {
    const auto ev = es.eigenvalues();
    Scalar big = Scalar(0);
    for (Eigen::Index i = 0; i < ev.size(); ++i) big = std::max(big, abs(ev(i)));
    const Scalar floor = std::sqrt(std::numeric_limits<Scalar>::epsilon()) * big;
    for (Eigen::Index i = 0; i < ev.size(); ++i) {
      const std::complex<Scalar> z(-abs(ev(i).real()), abs(ev(i).imag()));
      if (abs(z) <= floor || -z.real() <= floor) continue;  // no information
      mu.push_back(z);
      lo = std::min(lo, abs(z));
      hi = std::max(hi, abs(z));
    }
  }
  if (mu.empty()) {
    // No usable spectrum (e.g. A nilpotent): the closed loop lives at the
    // scale of the Riccati operator, estimate it from the data.
    const Scalar s = std::sqrt(std::sqrt(G.norm() * Q.norm())) + A.norm() / std::sqrt(Scalar(n));
    return s > Scalar(0) ? s : Scalar(1);
  }
  const int grid = 48;
  Scalar best = hi, best_c = std::numeric_limits<Scalar>::infinity();
  for (int j = 0; j <= grid; ++j) {
    const Scalar g = lo * exp(log(hi / lo) * Scalar(j) / Scalar(grid));
    Scalar c = Scalar(0);
    for (const auto& z : mu) c = std::max(c, abs((z + g) / (z - g)));
    if (c < best_c) {
      best_c = c;
      best = g;
    }
  }
  return best;
}

template <typename Scalar>
RiccatiResult<Scalar> solve_dare(const MatrixRef<Scalar>& A_in, const MatrixRef<Scalar>& B_in,
                                 const MatrixRef<Scalar>& Q_in, const MatrixRef<Scalar>& R_in,
                                 const RiccatiOptions<Scalar>& options) {
  using Matrix = riccati_detail::RMatrix<Scalar>;
  const char* who = "solve_dare";
  const Matrix A0 = A_in, B0 = B_in, Q = Q_in, R = R_in;
  const Matrix N = riccati_detail::validate_lq<Scalar>(A0, B0, Q, R, options.N);
  riccati_detail::validate_options(options);
  const Scalar alpha = options.alpha;
  if (!(std::isfinite(static_cast<long double>(alpha)) && alpha > Scalar(0) && alpha <= Scalar(1)))
    throw InvalidArgument("options.alpha", "must be in (0, 1] (is " + riccati_detail::fmt(alpha) + ")");
  if (options.method == RiccatiMethod::HamiltonianSchur)
    throw InvalidArgument("options.method", "HamiltonianSchur applies to solve_care only (use Automatic or Doubling)");
  const Matrix A = alpha == Scalar(1) ? A0 : Matrix(alpha * A0);
  const Matrix B = alpha == Scalar(1) ? B0 : Matrix(alpha * B0);
  const bool has_N = options.N.size() != 0 && N.norm() > Scalar(0);

  Eigen::LLT<Matrix> Rl(R);
  if (Rl.info() != Eigen::Success) throw InvalidArgument("R", "must be positive definite (Cholesky failed)");
  riccati_detail::ReducedLq<Scalar> red = riccati_detail::reduce_cross_term<Scalar>(A, B, Q, Rl, N, has_N);
  if (options.check_assumptions)
    riccati_detail::check_well_posed<Scalar>(red.A, B, red.Q, TimeDomain::Discrete, alpha < Scalar(1));

  const Scalar tol = options.residual_tolerance;
  auto residual_of = [&](const Matrix& P) { return riccati_detail::dare_residual<Scalar>(A, B, Q, R, N, P); };
  RiccatiResult<Scalar> out;
  riccati_detail::ResidualEval<Scalar> ev;
  Matrix Ak = red.A, Gk = red.G, P = red.Q;
  out.iterations =
      riccati_detail::structured_doubling<Scalar>(Ak, Gk, P, options.max_iterations, tol, residual_of, ev, who);

  // Hewer's Newton refinement, only while it pays.
  for (int s = 0; s < options.max_refinement_steps; ++s) {
    if (ev.relative <= tol && !(options.always_refine && s == 0)) break;
    if (!std::isfinite(static_cast<long double>(ev.relative))) break;
    Matrix Acl = A;
    Acl.noalias() -= B * ev.K;
    Matrix X;
    try {
      X = solve_stein(Acl, ev.Res);
    } catch (const NotWellPosedError& e) {
      // Acl numerically has a reciprocal eigenvalue pair (a mode within
      // ~eps ||A|| of the unit circle): the Newton step is undefined. Say so
      // instead of silently stopping.
      out.refinement_failed = true;
      out.refinement_failure = e.what();
      break;
    } catch (const NumericalError& e) {
      out.refinement_failed = true;
      out.refinement_failure = e.what();
      break;
    }
    Matrix Pn = P + X;
    riccati_detail::symmetrize(Pn);
    riccati_detail::ResidualEval<Scalar> en = residual_of(Pn);
    if (!(en.relative < ev.relative)) break;
    P.swap(Pn);
    ev = std::move(en);
    ++out.refinement_steps;
  }

  Matrix Acl = A;
  Acl.noalias() -= B * ev.K;
  out.closed_loop_eigenvalues = riccati_detail::eigenvalues_of<Scalar>(Acl, who);
  Scalar rho = Scalar(0);
  for (Eigen::Index i = 0; i < out.closed_loop_eigenvalues.size(); ++i)
    rho = std::max(rho, std::abs(out.closed_loop_eigenvalues(i)));
  out.relative_residual = ev.relative;
  if (!(rho < Scalar(1)))
    throw NumericalError(std::string(who) + ": result is not stabilising (closed-loop spectral radius " +
                             riccati_detail::fmt(rho) + ")",
                         static_cast<double>(ev.relative), out.iterations);
  if (!(ev.relative <= tol))
    throw NumericalError(std::string(who) + ": relative residual above residual_tolerance = " +
                             riccati_detail::fmt(tol),
                         static_cast<double>(ev.relative), out.iterations);
  out.forward_error_estimate =
      riccati_detail::forward_error_estimate<Scalar>(out.closed_loop_eigenvalues, false, ev, P);
  if (!(out.forward_error_estimate <= options.max_forward_error))
    throw NumericalError(std::string(who) + ": too ill-conditioned for the working precision: estimated forward "
                             "error " + riccati_detail::fmt(out.forward_error_estimate) +
                             " above options.max_forward_error = " + riccati_detail::fmt(options.max_forward_error) +
                             " (a closed-loop eigenvalue pair with |1 - lambda_i lambda_j| small)",
                         static_cast<double>(ev.relative), out.iterations);
  out.P = std::move(P);
  out.K = std::move(ev.K);
  out.method = RiccatiMethod::Doubling;
  return out;
}

template <typename Scalar>
RiccatiResult<Scalar> solve_care(const MatrixRef<Scalar>& A_in, const MatrixRef<Scalar>& B_in,
                                 const MatrixRef<Scalar>& Q_in, const MatrixRef<Scalar>& R_in,
                                 const RiccatiOptions<Scalar>& options) {
  using Matrix = riccati_detail::RMatrix<Scalar>;
  const char* who = "solve_care";
  const Matrix A = A_in, B = B_in, Q = Q_in, R = R_in;
  const Matrix N = riccati_detail::validate_lq<Scalar>(A, B, Q, R, options.N);
  riccati_detail::validate_options(options);
  if (options.alpha != Scalar(1))
    throw InvalidArgument("options.alpha",
                          "must be 1 for solve_care (the discrete alpha shift does not apply; for "
                          "the continuous decay of Sec. 3.4 pass A - alpha I)");
  const bool has_N = options.N.size() != 0 && N.norm() > Scalar(0);
  const Eigen::Index n = A.rows();

  Eigen::LLT<Matrix> Rl(R);
  if (Rl.info() != Eigen::Success) throw InvalidArgument("R", "must be positive definite (Cholesky failed)");
  riccati_detail::ReducedLq<Scalar> red = riccati_detail::reduce_cross_term<Scalar>(A, B, Q, Rl, N, has_N);
  if (options.check_assumptions)
    riccati_detail::check_well_posed<Scalar>(red.A, B, red.Q, TimeDomain::Continuous, false);

  const Scalar tol = options.residual_tolerance;
  auto residual_of = [&](const Matrix& P) { return riccati_detail::care_residual<Scalar>(A, B, Q, Rl, N, P); };
  RiccatiResult<Scalar> out;

  // Kleinman's Newton refinement, only while it pays.
  auto refine = [&](Matrix& P, riccati_detail::ResidualEval<Scalar>& ev) {
    for (int s = 0; s < options.max_refinement_steps; ++s) {
      if (ev.relative <= tol && !(options.always_refine && s == 0)) break;
      if (!std::isfinite(static_cast<long double>(ev.relative))) break;
      Matrix Acl = A;
      Acl.noalias() -= B * ev.K;
      Matrix X;
      try {
        X = solve_lyapunov(Acl, ev.Res);
      } catch (const NotWellPosedError& e) {  // Acl numerically has lambda_i + lambda_j = 0
        out.refinement_failed = true;
        out.refinement_failure = e.what();
        break;
      } catch (const NumericalError& e) {
        out.refinement_failed = true;
        out.refinement_failure = e.what();
        break;
      }
      Matrix Pn = P + X;
      riccati_detail::symmetrize(Pn);
      riccati_detail::ResidualEval<Scalar> en = residual_of(Pn);
      if (!(en.relative < ev.relative)) break;
      P.swap(Pn);
      ev = std::move(en);
      ++out.refinement_steps;
    }
  };
  // The acceptance tests; an empty string means accepted.
  auto reject_reason = [&](const riccati_detail::ResidualEval<Scalar>& ev, const Matrix& P) -> std::string {
    if (ev.K.size() == 0 || !ev.K.allFinite()) return "non-finite gain";
    Matrix Acl = A;
    Acl.noalias() -= B * ev.K;
    out.closed_loop_eigenvalues = riccati_detail::eigenvalues_of<Scalar>(Acl, who);
    Scalar re = -std::numeric_limits<Scalar>::infinity();
    for (Eigen::Index i = 0; i < out.closed_loop_eigenvalues.size(); ++i)
      re = std::max(re, out.closed_loop_eigenvalues(i).real());
    out.relative_residual = ev.relative;
    if (!(re < Scalar(0)))
      return "result is not stabilising (closed-loop max Re lambda " + riccati_detail::fmt(re) + ")";
    if (!(ev.relative <= tol))
      return "relative residual " + riccati_detail::fmt(ev.relative) + " above residual_tolerance = " +
             riccati_detail::fmt(tol);
    out.forward_error_estimate =
        riccati_detail::forward_error_estimate<Scalar>(out.closed_loop_eigenvalues, true, ev, P);
    if (!(out.forward_error_estimate <= options.max_forward_error))
      return "too ill-conditioned for the working precision: estimated forward error " +
             riccati_detail::fmt(out.forward_error_estimate) + " above options.max_forward_error = " +
             riccati_detail::fmt(options.max_forward_error) +
             " (a closed-loop eigenvalue pair with lambda_i + lambda_j near 0)";
    return std::string();
  };

  std::string doubling_failure;
  double doubling_residual = -1.0;
  if (options.method != RiccatiMethod::HamiltonianSchur) {
    try {
      // Cayley transform to a discrete-type symplectic pencil in standard form.
      const Scalar eps = std::numeric_limits<Scalar>::epsilon();
      Scalar gamma = riccati_detail::cayley_shift<Scalar>(red.A, red.G, red.Q);
      Matrix A0, G0, H0;
      bool ok = false;
      for (int attempt = 0; attempt < 6 && !ok; ++attempt, gamma *= Scalar(1.7)) {
        Matrix Ag = red.A;
        Ag.diagonal().array() -= gamma;
        Eigen::PartialPivLU<Matrix> luA(Ag);
        if (!(luA.rcond() > Scalar(1e3) * eps)) continue;
        const Matrix AiG = luA.solve(red.G);                              // A_g^-1 G
        // Eigen 3.4's LU has no transposed solve for these operands: factor A_g'
        // and W_g' too (2/3 n^3 each, small next to the doubling).
        Eigen::PartialPivLU<Matrix> luAt(Matrix(Ag.transpose()));
        const Matrix AitQ = luAt.solve(red.Q);                            // A_g^-T Q_ = (Q_ A_g^-1)'
        Matrix Wg = Ag.transpose();
        Wg.noalias() += red.Q * AiG;                                      // A_g' + Q_ A_g^-1 G
        Eigen::PartialPivLU<Matrix> luW(Wg);
        if (!(luW.rcond() > Scalar(1e3) * eps)) continue;
        Eigen::PartialPivLU<Matrix> luWt(Matrix(Wg.transpose()));
        A0 = Scalar(2) * gamma * luWt.solve(Matrix::Identity(n, n));      // 2g W^-T
        A0.diagonal().array() += Scalar(1);
        G0 = Scalar(2) * gamma * luWt.solve(Matrix(AiG.transpose())).transpose();  // 2g A_g^-1 G W^-1
        H0 = Scalar(2) * gamma * luW.solve(AitQ.transpose());                         // 2g W^-1 Q_ A_g^-1
        riccati_detail::symmetrize(G0);
        riccati_detail::symmetrize(H0);
        ok = A0.allFinite() && G0.allFinite() && H0.allFinite();
      }
      if (!ok)
        throw NumericalError(std::string(who) +
                             ": no usable Cayley shift (A - gamma I or the Hamiltonian shifted by gamma "
                             "numerically singular for every trial gamma)");
      riccati_detail::ResidualEval<Scalar> ev;
      Matrix P = H0;
      out.iterations = riccati_detail::structured_doubling<Scalar>(A0, G0, P, options.max_iterations, tol,
                                                                   residual_of, ev, who);
      refine(P, ev);
      doubling_failure = reject_reason(ev, P);
      doubling_residual = static_cast<double>(ev.relative);
      if (doubling_failure.empty()) {
        out.P = std::move(P);
        out.K = std::move(ev.K);
        out.method = RiccatiMethod::Doubling;
        // Step 6: on an ill-conditioned problem the Schur method may be the
        // more accurate one although the residuals look alike.
        if (options.method == RiccatiMethod::Automatic &&
            out.forward_error_estimate > Scalar(1e-4) * options.max_forward_error) {
          RiccatiResult<Scalar> doubling_result = out;
          const HamiltonianSchurResult<Scalar> hs = care_hamiltonian_schur<Scalar>(red.A, red.G, red.Q);
          bool schur_taken = false;
          if (hs.ok) {
            Matrix Ps = hs.X;
            riccati_detail::symmetrize(Ps);
            riccati_detail::ResidualEval<Scalar> es = residual_of(Ps);
            out.refinement_steps = 0;
            out.refinement_failed = false;
            out.refinement_failure.clear();
            refine(Ps, es);
            if (reject_reason(es, Ps).empty() && es.relative <= Scalar(10) * doubling_result.relative_residual) {
              out.P = std::move(Ps);
              out.K = std::move(es.K);
              out.method = RiccatiMethod::HamiltonianSchur;
              out.fallback_reason = "the doubling's result has an estimated forward error of " +
                                    riccati_detail::fmt(doubling_result.forward_error_estimate) +
                                    " (ill-conditioned problem); the Schur method's result, with a residual "
                                    "as small, is returned";
              schur_taken = true;
            }
          }
          if (!schur_taken) out = std::move(doubling_result);
        }
        return out;
      }
      doubling_failure = std::string(who) + ": " + doubling_failure;
    } catch (const NumericalError& e) {
      doubling_failure = e.what();
      doubling_residual = e.residual();
    }
    if (options.method == RiccatiMethod::Doubling)
      throw NumericalError(doubling_failure, doubling_residual, out.iterations);
  }

  // Fallback (or the requested method): the ordered Schur form of the
  // balanced Hamiltonian, then the same refinement and acceptance tests.
  const std::string tried = doubling_failure.empty() ? std::string() : " (doubling: " + doubling_failure + ")";
  const HamiltonianSchurResult<Scalar> hs = care_hamiltonian_schur<Scalar>(red.A, red.G, red.Q);
  if (!hs.ok)
    throw NumericalError(std::string(who) + ": Hamiltonian Schur method failed: " + hs.failure + tried,
                         doubling_residual, out.iterations);
  Matrix P = hs.X;
  riccati_detail::symmetrize(P);
  riccati_detail::ResidualEval<Scalar> ev = residual_of(P);
  out.refinement_steps = 0;
  out.refinement_failed = false;  // the fields describe the returned P's refinement
  out.refinement_failure.clear();
  refine(P, ev);
  const std::string why = reject_reason(ev, P);
  if (!why.empty())
    throw NumericalError(std::string(who) + ": Hamiltonian Schur method: " + why + tried,
                         static_cast<double>(ev.relative), out.iterations);
  out.P = std::move(P);
  out.K = std::move(ev.K);
  out.method = RiccatiMethod::HamiltonianSchur;
  out.fallback_reason = doubling_failure;
  return out;
}


template <typename Scalar>
DreResult<Scalar> solve_dre(const MatrixRef<Scalar>& A_in, const MatrixRef<Scalar>& B_in,
                            const MatrixRef<Scalar>& Q_in, const MatrixRef<Scalar>& R_in, int horizon,
                            const MatrixRef<Scalar>& terminal_in, const DreOptions<Scalar>& options) {
  using Matrix = riccati_detail::RMatrix<Scalar>;
  const Matrix A = A_in, B = B_in, Q = Q_in, R = R_in, Pt = terminal_in;
  const Matrix N = riccati_detail::validate_lq<Scalar>(A, B, Q, R, options.N);
  const Eigen::Index n = A.rows(), m = B.cols();
  if (horizon < 1) throw InvalidArgument("horizon", "must be >= 1");
  require_size("terminal", Pt, n, n);
  require_finite("terminal", Pt);
  require_positive_semidefinite("terminal", Pt);
  if (options.N.size() != 0 && N.norm() > Scalar(0)) {
    Eigen::LLT<Matrix> Rl(R);
    (void)riccati_detail::reduce_cross_term<Scalar>(A, B, Q, Rl, N, true);  // Q - N R^-1 N' >= 0
  }

  DreResult<Scalar> out;
  out.K.assign(static_cast<std::size_t>(horizon), Matrix());
  if (options.store_all_P) out.P.assign(static_cast<std::size_t>(horizon) + 1, Matrix());
  Matrix P = Pt;
  riccati_detail::symmetrize(P);
  if (options.store_all_P) out.P[static_cast<std::size_t>(horizon)] = P;
  const Matrix Nt = N.transpose();
  Matrix PA(n, n), PB(n, m), S(m, m), Y(m, n), Pn(n, n);
  Eigen::LLT<Matrix> llt(m);
  for (int k = horizon - 1; k >= 0; --k) {
    PA.noalias() = P * A;
    PB.noalias() = P * B;
    S = R;
    S.noalias() += B.transpose() * PB;
    llt.compute(S);
    if (llt.info() != Eigen::Success)
      throw NumericalError("solve_dre: R + B'P(k+1)B is not numerically positive definite at step k = " +
                           std::to_string(k));
    Y = Nt;
    Y.noalias() += PB.transpose() * A;                  // B'PA + N'
    llt.matrixL().solveInPlace(Y);                      // L^-1 (B'PA + N')
    Matrix& K = out.K[static_cast<std::size_t>(k)];
    K = llt.matrixU().solve(Y);                         // L^-T L^-1 (...)
    Pn = Q;
    Pn.template triangularView<Eigen::Lower>() += A.transpose() * PA;
    Pn.template triangularView<Eigen::Lower>() -= Y.transpose() * Y;
    riccati_detail::mirror_lower(Pn);
    P.swap(Pn);
    if (!P.allFinite())
      throw NumericalError("solve_dre: P(k) overflowed at step k = " + std::to_string(k));
    if (options.store_all_P) out.P[static_cast<std::size_t>(k)] = P;
  }
  out.P0 = std::move(P);
  return out;
}

}  // namespace riccati_detail
}  // namespace linalg
}  // namespace adastab
