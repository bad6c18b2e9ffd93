// adastab/baseline/optimal_passive.hpp -- the optimal passive (constant)
// semi-active control of thesis Sec. 3.4, "The Optimal Passive Control",
// Eqs. (3.86)-(3.98).
//
// Plant (Eq. 3.69, LyapunovSwitching's representation, physical units):
//     x' = A x + sum_j u_j B_j x + B_z z,   u in [u_min, u_max].
// Optionally with a disturbance model (Eq. 3.75) x_z' = F x_z, z~ = C_z x_z,
// E = B_z C_z, and the continuous alpha shift (Theorem 3.3), the augmented
// closed-loop matrix of a constant control u is (Eq. 3.86)
//     A~(u) = [[A + sum_j u_j B_j + alpha I, E], [0, F + alpha I]],
//     Q~ = blkdiag(Q, 0)                                             (3.87)
// (without a model: A~(u) = A + sum u_j B_j + alpha I, Q~ = Q). Its cost from
// x~0 is x~0' P(u) x~0 with (Eq. 3.88)
//     A~(u)' P(u) + P(u) A~(u) + Q~ = 0,
// finite exactly when A~(u) is Hurwitz. The two criteria:
//     F1(u) = x~0' P(u) x~0                   (Eq. 3.89, a given initial state)
//     F2(u) = tr(P(u)) / N,  N = n + n_z      (Eq. 3.92, x~0 uniform on the unit sphere)
// both of the form tr(W P(u)) = c' vec P(u) (Eqs. 3.96-3.98, W = x~0 x~0' resp. I/N;
// the thesis' c_2 = vec I omits the constant 1/N, which changes no minimiser).
// u0* = argmin over the box (Eq. 3.96), searched in the normalised units of
// Eq. (3.70), uh in [-1, 1]^m.
//
// Computing P(u):
//  * dense (default for small N): Bartels-Stewart, linalg::solve_lyapunov on
//    the real Schur form of A~(u) -- O(N^3) per evaluation;
//  * sparse Kronecker form (Eqs. 3.94-3.95): vec P = -X^-1 vec Q~ with the
//    column-stacking vec and
//        X(u) = I (x) A~(u)' + A~(u)' (x) I            (N^2 x N^2),
//    factored by UMFPACK (SuiteSparse, Eigen's UmfPackLU) for Scalar = double,
//    by Eigen's SparseLU (COLAMD) for other Scalar types. NOTE the transpose
//    in the first term: the thesis prints I (x) A~ + A~' (x) I, which is the
//    operator of A~ P + P A~ (not a Lyapunov operator, and its solution is not
//    symmetric); with the column-stacking vec, vec(A~' P) = (I (x) A~') vec P
//    and vec(P A~) = (A~' (x) I) vec P. (Eq. 3.93 displays a row-stacking
//    order; with it the correct sum is the same and the printed one is the
//    operator of A~' P + P A~', so the typo stands under either reading.) X is not symmetric (A~ is not), so
//    CHOLMOD (symmetric positive definite only) does not apply; forming the
//    normal equations X'X to make it applicable would square the condition
//    number, so we do not. KroneckerSolver::Auto uses the sparse path when
//    N^2 >= options.sparse_threshold. The dense path was faster at every size
//    measured, 11-65x for a banded A and 43-1800x for a dense A at N = 10..80
//    (docs/baselines_semi_active.md): the LU of the Kronecker sum fills in
//    (O(N^4)-O(N^6) work against O(N^3)). So the default threshold never
//    selects it; the sparse path is an independent check of the dense one and
//    an option for users whose measurements differ.
// A~(u) that is not Hurwitz (Assumption 3.5 violated by this u) has no finite
// cost: cost() returns +infinity.
//
// Search (Eq. 3.96 is a box-constrained, derivative-free problem here):
//  * NLopt (https://nlopt.readthedocs.io) LN_BOBYQA (default), LN_SBPLX or
//    LN_COBYLA on [-1, 1]^m, at most options.max_evaluations cost
//    evaluations, stopping at xtol_abs (in normalised units) or ftol_rel;
//  * the fixed-step random search the thesis suggests (Sec. 3.4): from the
//    current point, a trial at distance `rs_step` in a uniformly random
//    direction (projected onto the box) is accepted when it lowers the cost.
//    Read literally the step never changes and the search ends only at the
//    evaluation cap (rs_shrink = 1); by default the step is halved after
//    rs_max_failures consecutive failures and the search is Converged when
//    the step falls below rs_min_step. Seeded (rs_seed): deterministic.
// Infeasible trial points (A~(u) not Hurwitz, or a Lyapunov solve that fails)
// are answered inside the optimiser with the finite penalty
//     infeasible_penalty * F(start) * (1 + max(0, a(u)) / max(||A~(u)||_F, 1)),
// a(u) the spectral abscissa of A~(u): larger than the start's cost (so never
// accepted as an improvement), larger the more unstable u is (so the models
// of BOBYQA/COBYLA are pointed back), and finite (an infinity or NaN would
// break NLopt's quadratic/linear models). The result is the best FEASIBLE
// point evaluated, whatever NLopt returned; the start must be feasible.
//
// Preconditions (each failure names the argument):
//   the plant as for Passive (baseline/passive.hpp); Q n x n symmetric PSD;
//   options.F empty or square n_z x n_z with options.C_z n_d x n_z, B_z n x n_d
//   (DimensionError); alpha finite and <= 0, and F + alpha I Hurwitz
//   (Theorem 3.3; NotWellPosedError "options.alpha"); criterion InitialState:
//   x0 of size N, finite, non-zero (DimensionError / InvalidArgument
//   "options.x0"); start empty or of size m within [-1, 1] (normalised units);
//   max_evaluations >= 1; tolerances finite >= 0; initial_step in (0, 2];
//   infeasible_penalty > 1; rs_step in (0, 2], rs_shrink in (0, 1],
//   rs_min_step > 0, rs_max_failures >= 0; sparse_threshold >= 0.
// @throws DimensionError, InvalidArgument, NotWellPosedError as above;
//         NotWellPosedError "options.start" when the start is not stabilising.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <Eigen/UmfPackSupport>
#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "adastab/baseline/passive.hpp"
#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/linalg/lyapunov.hpp"
#include "adastab/linalg/schur.hpp"

namespace adastab {
namespace baseline {

/// Criterion of the optimal passive control.
enum class PassiveCriterion {
  InitialState,    ///< F1 = x~0' P x~0, Eq. (3.89)
  UnitSphereMean,  ///< F2 = tr(P) / N, Eq. (3.92)
};

/// How P(u) is computed.
enum class KroneckerSolver {
  Auto,    ///< Sparse when N^2 >= sparse_threshold, else Dense
  Dense,   ///< Bartels-Stewart (linalg::solve_lyapunov)
  Sparse,  ///< sparse LU of the Kronecker sum, Eqs. (3.94)-(3.95)
};

/// Search method for Eq. (3.96).
enum class PassiveSearchMethod {
  NloptBobyqa,            ///< NLopt LN_BOBYQA (bound-constrained quadratic models; default)
  NloptSbplx,             ///< NLopt LN_SBPLX (Subplex, Nelder-Mead on subspaces)
  NloptCobyla,            ///< NLopt LN_COBYLA (linear models)
  FixedStepRandomSearch,  ///< the thesis' suggestion, see the header comment
};

template <typename Scalar>
struct OptimalPassiveOptions {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  PassiveCriterion criterion = PassiveCriterion::UnitSphereMean;
  /// Augmented initial state x~0 = [x0; x_z0] (size n + n_z) for InitialState.
  Vector x0;
  /// Optional disturbance model (Eq. 3.75): F n_z x n_z, C_z n_d x n_z, E = B_z C_z.
  Matrix F, C_z;
  /// Continuous alpha shift (Theorem 3.3), <= 0; F + alpha I must be Hurwitz.
  Scalar alpha = Scalar(0);

  KroneckerSolver solver = KroneckerSolver::Auto;
  /// Auto: sparse Kronecker path when N^2 >= sparse_threshold (default: never,
  /// see the header comment for the measurements).
  Eigen::Index sparse_threshold = std::numeric_limits<Eigen::Index>::max();

  PassiveSearchMethod method = PassiveSearchMethod::NloptBobyqa;
  /// Cap on cost evaluations (Lyapunov solves), the start included.
  int max_evaluations = 1000;
  /// NLopt: absolute tolerance on uh (normalised units) and relative on the cost.
  Scalar xtol_abs = Scalar(1e-7);
  Scalar ftol_rel = Scalar(1e-10);
  /// NLopt's initial step (trust-region radius for BOBYQA), normalised units.
  Scalar initial_step = Scalar(0.25);
  /// Start in [-1, 1]^m (normalised). Empty: the centre of the box, uh = 0.
  Vector start;
  /// Factor of the infeasibility penalty (see the header comment), > 1.
  Scalar infeasible_penalty = Scalar(1e6);

  /// Fixed-step random search.
  Scalar rs_step = Scalar(0.25);
  Scalar rs_shrink = Scalar(0.5);
  Scalar rs_min_step = Scalar(1e-6);
  /// Consecutive failures before the step shrinks; 0: 4 (m + 1).
  int rs_max_failures = 0;
  unsigned rs_seed = 1;
};

/// Solves A' X + X A + Q = 0 through the sparse Kronecker form (Eqs. 3.94-3.95):
/// (I (x) A' + A' (x) I) vec X = -vec Q, column-stacking vec. UMFPACK for
/// double, Eigen's SparseLU otherwise. The result is symmetrised.
/// @throws DimensionError / InvalidArgument on bad A, Q (as solve_lyapunov);
///         NotWellPosedError "A" when the Kronecker sum is numerically singular;
///         NumericalError when the relative residual
///         ||A'X + XA + Q||_F / (2 ||A||_F ||X||_F + ||Q||_F) exceeds sqrt(eps).
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> solve_lyapunov_kronecker(
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& A,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& Q) {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using SpMat = Eigen::SparseMatrix<Scalar, Eigen::ColMajor, int>;
  require_square("A", A);
  require_finite("A", A);
  require_size("Q", Q, A.rows(), A.rows());
  require_finite("Q", Q);
  require_symmetric("Q", Q);
  const Eigen::Index N = A.rows();
  const Eigen::Index N2 = N * N;
  if (N2 > static_cast<Eigen::Index>(std::numeric_limits<int>::max()))
    throw DimensionError("A", "is too large for a Kronecker system with int indices");
  // Row (i, j) <-> i + N j. vec(A'X): sum_k A(k, i) X(k, j); vec(X A): sum_k X(i, k) A(k, j).
  std::vector<Eigen::Triplet<Scalar, int>> trip;
  const Eigen::Index nnzA = (A.array() != Scalar(0)).count();
  trip.reserve(static_cast<std::size_t>(2 * nnzA * N));
  for (Eigen::Index j = 0; j < N; ++j)
    for (Eigen::Index i = 0; i < N; ++i) {
      const int row = static_cast<int>(i + N * j);
      for (Eigen::Index k = 0; k < N; ++k) {
        if (A(k, i) != Scalar(0)) trip.emplace_back(row, static_cast<int>(k + N * j), A(k, i));
        if (A(k, j) != Scalar(0)) trip.emplace_back(row, static_cast<int>(i + N * k), A(k, j));
      }
    }
  SpMat X(static_cast<int>(N2), static_cast<int>(N2));
  X.setFromTriplets(trip.begin(), trip.end());  // duplicates (k = i, k = j) are summed
  X.makeCompressed();
  Vector rhs = -Eigen::Map<const Vector>(Q.data(), N2);
  Vector v;
  if constexpr (std::is_same<Scalar, double>::value) {
    Eigen::UmfPackLU<SpMat> lu;
    lu.compute(X);
    if (lu.info() != Eigen::Success)
      throw NotWellPosedError("A", "gives a numerically singular Kronecker sum I (x) A' + A' (x) I "
                                   "(UMFPACK factorisation failed: lambda_i + lambda_j ~ 0)");
    v = lu.solve(rhs);
    if (lu.info() != Eigen::Success) throw NumericalError("UMFPACK solve of the Kronecker system failed");
  } else {
    Eigen::SparseLU<SpMat, Eigen::COLAMDOrdering<int>> lu;
    lu.compute(X);
    if (lu.info() != Eigen::Success)
      throw NotWellPosedError("A", "gives a numerically singular Kronecker sum I (x) A' + A' (x) I "
                                   "(SparseLU factorisation failed: lambda_i + lambda_j ~ 0)");
    v = lu.solve(rhs);
    if (lu.info() != Eigen::Success) throw NumericalError("SparseLU solve of the Kronecker system failed");
  }
  Matrix P = Eigen::Map<const Matrix>(v.data(), N, N);
  P = ((P + P.transpose()) / Scalar(2)).eval();
  const Scalar res = (A.transpose() * P + P * A + Q).norm() /
                     std::max(Scalar(2) * A.norm() * P.norm() + Q.norm(), std::numeric_limits<Scalar>::min());
  if (!(res <= std::sqrt(std::numeric_limits<Scalar>::epsilon())))
    throw NumericalError("sparse Kronecker Lyapunov solve: residual above sqrt(eps)", static_cast<double>(res));
  return P;
}

/// The cost functional of Eqs. (3.88)-(3.92) of a constant control.
template <typename Scalar>
class PassiveCost {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Options = OptimalPassiveOptions<Scalar>;

  PassiveCost(const Matrix& A, const std::vector<Matrix>& B, const Matrix& B_z, const Vector& u_min,
              const Vector& u_max, const Matrix& Q, const Options& options = Options())
      : A_(A), B_(B), opt_(options) {
    detail::validate_semi_active_plant(A, B, B_z, u_min, u_max);
    n_ = A.rows();
    m_ = static_cast<Eigen::Index>(B.size());
    require_size("Q", Q, n_, n_);
    require_finite("Q", Q);
    require_positive_semidefinite("Q", Q);
    if (!(std::isfinite(static_cast<double>(options.alpha)) && options.alpha <= Scalar(0)))
      throw InvalidArgument("options.alpha", "must be finite and <= 0 (continuous alpha shift, Theorem 3.3)");
    nz_ = options.F.rows();
    if (nz_ > 0 || options.F.cols() > 0) {
      require_square("options.F", options.F);
      require_finite("options.F", options.F);
      require_size("options.C_z", options.C_z, B_z.cols(), nz_);
      require_finite("options.C_z", options.C_z);
      E_ = B_z * options.C_z;
      const Matrix Fs = options.F + options.alpha * Matrix::Identity(nz_, nz_);
      linalg::RealSchurFactor<Scalar> f(Fs, "options.F");
      Scalar re;
      if (!detail::is_hurwitz(f, &re)) {
        std::ostringstream msg;
        msg << "must make F + alpha I Hurwitz (Theorem 3.3: alpha < -max Re lambda(F)); max Re lambda(F + "
               "alpha I) = "
            << static_cast<double>(re);
        throw NotWellPosedError("options.alpha", msg.str());
      }
    } else if (options.C_z.size() != 0) {
      throw DimensionError("options.C_z", "must be empty when options.F is empty");
    }
    N_ = n_ + nz_;
    Qt_ = Matrix::Zero(N_, N_);
    Qt_.topLeftCorner(n_, n_) = (Q + Q.transpose()) / Scalar(2);
    if (options.criterion == PassiveCriterion::InitialState) {
      require_size("options.x0", options.x0, N_, 1);
      require_finite("options.x0", options.x0);
      if (!(options.x0.norm() > Scalar(0))) throw InvalidArgument("options.x0", "must be non-zero");
    }
    if (options.sparse_threshold < 0) throw InvalidArgument("options.sparse_threshold", "must be >= 0");
    sparse_ = options.solver == KroneckerSolver::Sparse ||
              (options.solver == KroneckerSolver::Auto && N_ * N_ >= options.sparse_threshold);
    center_ = (u_max + u_min) / Scalar(2);
    half_ = (u_max - u_min) / Scalar(2);
  }

  Eigen::Index augmented_size() const noexcept { return N_; }
  Eigen::Index input_size() const noexcept { return m_; }
  /// True when P(u) is computed by the sparse Kronecker path.
  bool uses_sparse() const noexcept { return sparse_; }
  const Vector& center() const noexcept { return center_; }
  const Vector& half_range() const noexcept { return half_; }
  /// Physical control of a normalised one (inverse of Eq. 3.70).
  Vector physical(const Vector& uh) const { return center_ + half_.cwiseProduct(uh); }

  /// A~(u), Eq. (3.86); u in physical units.
  Matrix augmented_matrix(const Vector& u) const {
    require_size("u", u, m_, 1);
    Matrix At = Matrix::Zero(N_, N_);
    At.topLeftCorner(n_, n_) = detail::closed_loop(A_, B_, u);
    At.topLeftCorner(n_, n_).diagonal().array() += opt_.alpha;
    if (nz_ > 0) {
      At.topRightCorner(n_, nz_) = E_;
      At.bottomRightCorner(nz_, nz_) = opt_.F;
      At.bottomRightCorner(nz_, nz_).diagonal().array() += opt_.alpha;
    }
    return At;
  }
  const Matrix& augmented_weight() const noexcept { return Qt_; }

  /// P(u) of Eq. (3.88) by the configured path.
  /// @throws NotWellPosedError "u" when A~(u) is not Hurwitz.
  Matrix lyapunov_solution(const Vector& u) const {
    Scalar a;
    Matrix P;
    if (!solve(u, P, a)) {
      std::ostringstream msg;
      msg << "must make A~(u) Hurwitz (Assumption 3.5 with the alpha shift); spectral abscissa "
          << static_cast<double>(a);
      throw NotWellPosedError("u", msg.str());
    }
    return P;
  }

  /// F1 or F2 of u (physical units); +infinity when A~(u) is not Hurwitz.
  Scalar operator()(const Vector& u) const {
    Scalar a;
    return evaluate(u, a);
  }
  /// Same, and the spectral abscissa a of A~(u) (of A0(u) + alpha I on the sparse path).
  Scalar evaluate(const Vector& u, Scalar& abscissa) const {
    Matrix P;
    if (!solve(u, P, abscissa)) return std::numeric_limits<Scalar>::infinity();
    return criterion(P);
  }
  /// tr(W P): F1 = x~0' P x~0, F2 = tr(P) / N.
  Scalar criterion(const Matrix& P) const {
    if (opt_.criterion == PassiveCriterion::InitialState) return opt_.x0.dot(P * opt_.x0);
    return P.trace() / static_cast<Scalar>(N_);
  }

 private:
  bool solve(const Vector& u, Matrix& P, Scalar& abscissa) const {
    require_size("u", u, m_, 1);
    require_finite("u", u);
    const Matrix At = augmented_matrix(u);
    try {
      if (!sparse_) {
        linalg::RealSchurFactor<Scalar> f(At, "A~(u)");
        if (!detail::is_hurwitz(f, &abscissa)) return false;
        P = linalg::solve_lyapunov(f, Qt_);
      } else {
        // Spectrum of the block-triangular A~: the F block was checked at construction.
        const Matrix A0 = At.topLeftCorner(n_, n_);
        linalg::RealSchurFactor<Scalar> f(A0, "A~(u)");
        if (!detail::is_hurwitz(f, &abscissa)) return false;
        P = solve_lyapunov_kronecker<Scalar>(At, Qt_);
      }
    } catch (const NotWellPosedError&) {
      return false;
    } catch (const NumericalError&) {
      return false;
    }
    return P.allFinite();
  }

  Matrix A_;
  std::vector<Matrix> B_;
  Options opt_;
  Matrix E_, Qt_;
  Vector center_, half_;
  Eigen::Index n_ = 0, m_ = 0, nz_ = 0, N_ = 0;
  bool sparse_ = false;
};

namespace detail {

template <typename Scalar>
struct PassiveSearchState {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  const PassiveCost<Scalar>* cost = nullptr;
  Scalar penalty_base = Scalar(0);
  int evaluations = 0;
  Vector best;
  Scalar best_f = std::numeric_limits<Scalar>::infinity();

  /// Cost of a normalised point (clamped to the box), with the penalty.
  Scalar operator()(const Vector& uh_in) {
    const Vector uh = uh_in.cwiseMax(Scalar(-1)).cwiseMin(Scalar(1));
    Scalar a = Scalar(0);
    ++evaluations;
    const Vector u = cost->physical(uh);
    const Scalar f = cost->evaluate(u, a);
    if (std::isfinite(static_cast<double>(f))) {
      if (f < best_f) {
        best_f = f;
        best = uh;
      }
      return f;
    }
    const Scalar scale = std::max(cost->augmented_matrix(u).norm(), Scalar(1));
    const Scalar ap = std::isfinite(static_cast<double>(a)) ? std::max(a, Scalar(0)) : Scalar(0);
    return penalty_base * (Scalar(1) + ap / scale);
  }
};

template <typename Scalar>
double nlopt_objective(const std::vector<double>& x, std::vector<double>& /*grad: derivative-free*/,
                       void* data) {
  auto* st = static_cast<PassiveSearchState<Scalar>*>(data);
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> uh(static_cast<Eigen::Index>(x.size()));
  for (std::size_t i = 0; i < x.size(); ++i) uh(static_cast<Eigen::Index>(i)) = static_cast<Scalar>(x[i]);
  try {
    return static_cast<double>((*st)(uh));
  } catch (...) {
    // Nothing may escape into NLopt's C code; an unexpected failure is an infeasible point.
    return static_cast<double>(st->penalty_base);
  }
}

template <typename Scalar>
void validate_search_options(const OptimalPassiveOptions<Scalar>& o, Eigen::Index m) {
  auto finite_nonneg = [](const char* nm, Scalar v) {
    if (!(std::isfinite(static_cast<double>(v)) && v >= Scalar(0))) throw InvalidArgument(nm, "must be finite and >= 0");
  };
  if (o.max_evaluations < 1) throw InvalidArgument("options.max_evaluations", "must be >= 1");
  finite_nonneg("options.xtol_abs", o.xtol_abs);
  finite_nonneg("options.ftol_rel", o.ftol_rel);
  if (!(o.initial_step > Scalar(0) && o.initial_step <= Scalar(2)))
    throw InvalidArgument("options.initial_step", "must be in (0, 2] (normalised units)");
  if (!(std::isfinite(static_cast<double>(o.infeasible_penalty)) && o.infeasible_penalty > Scalar(1)))
    throw InvalidArgument("options.infeasible_penalty", "must be finite and > 1");
  if (!(o.rs_step > Scalar(0) && o.rs_step <= Scalar(2)))
    throw InvalidArgument("options.rs_step", "must be in (0, 2] (normalised units)");
  if (!(o.rs_shrink > Scalar(0) && o.rs_shrink <= Scalar(1)))
    throw InvalidArgument("options.rs_shrink", "must be in (0, 1]");
  if (!(std::isfinite(static_cast<double>(o.rs_min_step)) && o.rs_min_step > Scalar(0)))
    throw InvalidArgument("options.rs_min_step", "must be finite and > 0");
  if (o.rs_max_failures < 0) throw InvalidArgument("options.rs_max_failures", "must be >= 0");
  if (o.start.size() != 0) {
    require_size("options.start", o.start, m, 1);
    require_finite("options.start", o.start);
    if ((o.start.array().abs() > Scalar(1)).any())
      throw InvalidArgument("options.start", "must lie in [-1, 1]^m (normalised units, Eq. 3.70)");
  }
}

}  // namespace detail

/// The optimal passive control u0* = argmin F1 or F2 over the box (Eq. 3.96).
template <typename Scalar>
OptimalPassiveResult<Scalar> optimal_passive(
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& A,
    const std::vector<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& B,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& B_z,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& u_min, const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& u_max,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& Q,
    const OptimalPassiveOptions<Scalar>& options = OptimalPassiveOptions<Scalar>()) {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  const PassiveCost<Scalar> cost(A, B, B_z, u_min, u_max, Q, options);
  const Eigen::Index m = cost.input_size();
  detail::validate_search_options(options, m);

  detail::PassiveSearchState<Scalar> st;
  st.cost = &cost;
  const Vector start = options.start.size() ? Vector(options.start) : Vector(Vector::Zero(m));
  Scalar a0 = Scalar(0);
  const Scalar f0 = cost.evaluate(cost.physical(start), a0);
  st.evaluations = 1;
  st.best = start;
  st.best_f = f0;
  if (!std::isfinite(static_cast<double>(f0)))
    throw NotWellPosedError("options.start", "must be a stabilising constant control (Assumption 3.5): "
                                             "A~(u) is not Hurwitz at the start (normalised units; default "
                                             "the centre of the box)");
  st.penalty_base = options.infeasible_penalty * std::max(f0, std::numeric_limits<Scalar>::min());

  OptimalPassiveResult<Scalar> r;
  if (options.method == PassiveSearchMethod::FixedStepRandomSearch) {
    std::mt19937 rng(options.rs_seed);
    std::normal_distribution<double> gauss(0.0, 1.0);
    const int max_fail = options.rs_max_failures > 0 ? options.rs_max_failures : static_cast<int>(4 * (m + 1));
    Vector x = start, d(m);
    Scalar fx = f0, step = options.rs_step;
    int failures = 0;
    r.status = OptimisationStatus::MaxEvaluationsReached;
    r.message = "random search: evaluation cap reached";
    while (st.evaluations < options.max_evaluations) {
      Scalar dn = Scalar(0);
      while (!(dn > Scalar(0))) {
        for (Eigen::Index i = 0; i < m; ++i) d(i) = static_cast<Scalar>(gauss(rng));
        dn = d.norm();
      }
      const Vector trial = (x + (step / dn) * d).cwiseMax(Scalar(-1)).cwiseMin(Scalar(1));
      const Scalar ft = st(trial);
      if (ft < fx) {
        x = trial;
        fx = ft;
        failures = 0;
      } else if (++failures >= max_fail) {
        failures = 0;
        step *= options.rs_shrink;
        if (step < options.rs_min_step) {
          r.status = OptimisationStatus::Converged;
          r.message = "random search: step below rs_min_step";
          break;
        }
      }
    }
  } else {
    nlopt::algorithm alg = nlopt::LN_BOBYQA;
    if (options.method == PassiveSearchMethod::NloptSbplx) alg = nlopt::LN_SBPLX;
    if (options.method == PassiveSearchMethod::NloptCobyla) alg = nlopt::LN_COBYLA;
    const unsigned dim = static_cast<unsigned>(m);
    nlopt::opt opt(alg, dim);
    opt.set_lower_bounds(std::vector<double>(dim, -1.0));
    opt.set_upper_bounds(std::vector<double>(dim, 1.0));
    opt.set_min_objective(&detail::nlopt_objective<Scalar>, &st);
    // The start was evaluated above and counts against the cap.
    opt.set_maxeval(std::max(options.max_evaluations - 1, 1));
    opt.set_xtol_abs(std::vector<double>(dim, static_cast<double>(options.xtol_abs)));
    opt.set_ftol_rel(static_cast<double>(options.ftol_rel));
    opt.set_initial_step(std::vector<double>(dim, static_cast<double>(options.initial_step)));
    std::vector<double> x(dim);
    for (unsigned i = 0; i < dim; ++i) x[i] = static_cast<double>(start(static_cast<Eigen::Index>(i)));
    double fval = 0;
    try {
      const nlopt::result res = opt.optimize(x, fval);
      r.nlopt_code = static_cast<int>(res);
      if (res == nlopt::MAXEVAL_REACHED || res == nlopt::MAXTIME_REACHED) {
        r.status = OptimisationStatus::MaxEvaluationsReached;
        r.message = "NLopt: evaluation cap reached";
      } else {
        r.status = OptimisationStatus::Converged;
        r.message = res == nlopt::XTOL_REACHED   ? "NLopt: xtol_abs reached"
                    : res == nlopt::FTOL_REACHED ? "NLopt: ftol_rel reached"
                                                 : "NLopt: success";
      }
    } catch (const nlopt::roundoff_limited& e) {
      r.status = OptimisationStatus::RoundoffLimited;
      r.nlopt_code = static_cast<int>(nlopt::ROUNDOFF_LIMITED);
      r.message = std::string("NLopt: roundoff limited: ") + e.what();
    } catch (const std::exception& e) {
      r.status = OptimisationStatus::Failed;
      r.nlopt_code = static_cast<int>(nlopt::FAILURE);
      r.message = std::string("NLopt: ") + e.what();
    }
  }
  r.u0_normalised = st.best;
  r.u0 = cost.physical(st.best).cwiseMax(u_min).cwiseMin(u_max);
  r.cost = st.best_f;
  r.evaluations = st.evaluations;
  return r;
}

}  // namespace baseline
}  // namespace adastab
