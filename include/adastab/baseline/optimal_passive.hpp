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
// Compilation and scalar types: NLopt and UMFPACK are private to the
// library. Their calls are compiled once, in src/baseline/optimal_passive.cpp
// (component adastab::optimize, which links NLopt and UMFPACK); no installed
// header includes <nlopt.hpp> or <Eigen/UmfPackSupport>. Scalar = double is
// instantiated there; float and long double instantiate from
// optimal_passive_impl.hpp: their sparse Kronecker path uses Eigen's SparseLU
// and their NLopt search runs through the same double-precision driver
// (NLopt works in double; the cost is evaluated in Scalar), so every real
// Scalar works and links against adastab::optimize.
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

#include <limits>
#include <string>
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
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& Q);

/// The cost functional of Eqs. (3.88)-(3.92) of a constant control.
template <typename Scalar>
class PassiveCost {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Options = OptimalPassiveOptions<Scalar>;

  PassiveCost(const Matrix& A, const std::vector<Matrix>& B, const Matrix& B_z, const Vector& u_min,
              const Vector& u_max, const Matrix& Q, const Options& options = Options());

  Eigen::Index augmented_size() const noexcept { return N_; }
  Eigen::Index input_size() const noexcept { return m_; }
  /// True when P(u) is computed by the sparse Kronecker path.
  bool uses_sparse() const noexcept { return sparse_; }
  const Vector& center() const noexcept { return center_; }
  const Vector& half_range() const noexcept { return half_; }
  /// Physical control of a normalised one (inverse of Eq. 3.70).
  Vector physical(const Vector& uh) const;

  /// A~(u), Eq. (3.86); u in physical units.
  Matrix augmented_matrix(const Vector& u) const;
  const Matrix& augmented_weight() const noexcept { return Qt_; }

  /// P(u) of Eq. (3.88) by the configured path.
  /// @throws NotWellPosedError "u" when A~(u) is not Hurwitz.
  Matrix lyapunov_solution(const Vector& u) const;

  /// F1 or F2 of u (physical units); +infinity when A~(u) is not Hurwitz.
  Scalar operator()(const Vector& u) const;
  /// Same, and the spectral abscissa a of A~(u) (of A0(u) + alpha I on the sparse path).
  Scalar evaluate(const Vector& u, Scalar& abscissa) const;
  /// tr(W P): F1 = x~0' P x~0, F2 = tr(P) / N.
  Scalar criterion(const Matrix& P) const;

 private:
  bool solve(const Vector& u, Matrix& P, Scalar& abscissa) const;

  Matrix A_;
  std::vector<Matrix> B_;
  Options opt_;
  Matrix E_, Qt_;
  Vector center_, half_;
  Eigen::Index n_ = 0, m_ = 0, nz_ = 0, N_ = 0;
  bool sparse_ = false;
};

/// The optimal passive control u0* = argmin F1 or F2 over the box (Eq. 3.96).
template <typename Scalar>
OptimalPassiveResult<Scalar> optimal_passive(
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& A,
    const std::vector<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& B,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& B_z,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& u_min, const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& u_max,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& Q,
    const OptimalPassiveOptions<Scalar>& options = OptimalPassiveOptions<Scalar>());

}  // namespace baseline
}  // namespace adastab

#include "adastab/baseline/optimal_passive_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace baseline {
extern template Eigen::MatrixXd solve_lyapunov_kronecker<double>(const Eigen::MatrixXd&, const Eigen::MatrixXd&);
extern template class PassiveCost<double>;
extern template OptimalPassiveResult<double> optimal_passive<double>(const Eigen::MatrixXd&,
                                                                     const std::vector<Eigen::MatrixXd>&,
                                                                     const Eigen::MatrixXd&, const Eigen::VectorXd&,
                                                                     const Eigen::VectorXd&, const Eigen::MatrixXd&,
                                                                     const OptimalPassiveOptions<double>&);
}  // namespace baseline
}  // namespace adastab
