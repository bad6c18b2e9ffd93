// adastab/baseline/open_loop_optimal.hpp -- open-loop optimal semi-active
// control with full knowledge of the disturbance trajectory: the
// near-optimality yardstick of thesis Sec. 5.3 ("comparative control 2",
// the explicit problem (2.3) without approximating the disturbance).
//
// Component: adastab::optimize (NLopt); adastab::adastab links it.
//
// Problem (Eq. (2.3) with the plant (2.37) / (3.69) and the cost (2.39),
// (5.78)). Plant, continuous time, bilinear in the control as in
// control/lyapunov_switching.hpp, plus an optional affine (active) input:
//     x' = A x + sum_j u_j (B_j x + b_j) + B_z z(t),   x(0) = x0,
// b_j = column j of B_u (Eq. (2.33); B_u empty: purely semi-active), z(t) the
// KNOWN disturbance. Control piecewise constant on the grid t_k = k h,
//     u(t) = u_k on [k h, (k+1) h),  k = 0..N-1,   u_k in [lo, hi] (a box,
// default [-1, 1]^m as Eq. (5.59); pass the LyapunovSwitching box u_min, u_max
// to work in physical units). Cost
//     J(u) = int_0^{N h} x'Q x + u'R u dt     (R optional: empty = none).
// The disturbance is given by samples on the sub-grid t_i = i delta,
// delta = h / s (s = `substeps`, s = 1: the control grid), i = 0..N s, and is
//  * ZeroOrder:  z(t) = z_i on [t_i, t_{i+1})     (N s samples; an (N s + 1)th is ignored),
//  * FirstOrder: z(t) linear between z_i and z_{i+1} (N s + 1 samples).
// For this piecewise-polynomial z the discretisation below is exact; how
// well it represents a continuous load (e.g. the moving load (5.77)) is the
// caller's choice of s and of the hold.
//
// Exact discretisation (Van Loan 1978). On sub-interval i (control k = i / s)
// with tau in [0, delta] the augmented state xi = [x; c; c tau] (c: a power of
// two, see balancing; the last entry only for FirstOrder, p = n + 1 or n + 2)
// obeys xi' = G_i xi with
//     G_i = [[M_k, (B_u u_k + B_z z_i)/c, B_z (z_{i+1} - z_i)/(c delta)],
//            [0,   0,                     0                           ],
//            [0,   1,                     0                           ]],  M_k = A + sum_j u_kj B_j,
// and with C_i = delta [[-G_i', sw Qxi], [0, G_i]], Qxi = blkdiag(Q, 0),
//     E_i = expm(C_i) = [[*, E12], [0, E22]],  E22 = e^{G_i delta},
//     x_{i+1} = (E22 zt_i)(0:n),   zt_i = [x_i; c; 0],
//     l_i = int_{t_i}^{t_{i+1}} x'Qx + u'Ru dt = zt_i' E22' E12 zt_i / sw + delta u_k'R u_k,
// J = sum_i l_i -- no quadrature error; the only error is the Pade
// exponential's (backward stable, Higham 2005).
//
// Exact gradient (adjoint / backward recursion). With lambda_{Ns} = 0 and
//     lambda_i = dJ_{>=i}/dx_i = [(E22' E12 + E12' E22) zt_i / sw + E22' lt]_{0:n},
//     lt = [lambda_{i+1}; 0],
// the change of l_i + lambda_{i+1}' x_{i+1} under dC is <dE, S_i> (Frobenius)
// with dE = L(C_i, dC) the Frechet derivative of expm and
//     S_i = [[0, E22 zt zt' / sw], [0, (E12 zt / sw + lt) zt']].
// dC/du_kj = delta blkdiag(-G_j', G_j), G_j = dG/du_kj = [[B_j, b_j/c, 0], 0, 0].
// Two ways to evaluate <L(C, dC_j), S> (GradientMethod):
//  * Adjoint (default): L(C, .)* = L(C', .) (Higham, Functions of Matrices,
//    2008, Sec. 3.2: L(C, E) = int_0^1 e^{sC} E e^{(1-s)C} ds), so with
//    Y = L(C', S_i), one exponential per sub-interval for all j:
//        dJ/du_kj += delta (<B_j, (Y22 - Y11')(0:n, 0:n)> + b_j' (Y22 - Y11')(0:n, n) / c).
//  * Directional: L(C, dC_j) for each j separately.
// Both take L(X, D) as the upper-right block of expm([[X, D], [0, X]])
// (Najfeld & Havel 1995; Higham 2008, Eq. (3.16)). Plus 2 delta (R u_k)_j
// per sub-interval.
// Cost per evaluation: N s exponentials of order 2p (the cost, the forward
// sweep); per gradient in addition N s (Adjoint) or N s m (Directional)
// exponentials of order 4p -- O(N m) as the brief asks for Directional,
// O(N) for Adjoint. Cached: everything independent of u (B_z z_i, the
// scales, Qxi) at construction; the forward sweep (E12, E22, zt per
// sub-interval: O(N s p^2) memory) of the last u, so that cost() and
// cost_and_gradient() at the same u share it.
//
// Balancing (exact, by powers of two, as discretize/zoh.hpp): Eigen picks the
// number of squarings from the 1-norm of the whole block, so the input
// columns (c), the weight (sw) and the direction block of each Frechet
// exponential are scaled down to the norm of M at the centre of the box
// (or 1/delta) before the exponential. The cost G12 block contains
// e^{-G'delta}: for ||G delta|| >> 1 with strongly damped modes accuracy is
// lost by cancellation (see zoh.hpp); sampled structural models have
// ||G delta|| = O(1).
//
// Solver: NLopt (Johnson, "The NLopt nonlinear-optimization package"),
// bound-constrained gradient algorithms LD_LBFGS (default; limited memory, so
// N m in the thousands is fine), LD_MMA, LD_CCSAQ (Svanberg 2002), LD_SLSQP
// (Kraft 1988; dense, small problems only). Stopping: xtol_rel, xtol_abs,
// ftol_rel, max_evaluations, max_seconds. Optional multistart (uniform random
// starts in the box, seeded) after the first start u_start (default: the
// centre of the box; pass a constant u0 for a warm start from passive control).
// The best point ever evaluated is returned (NLopt's LBFGS may end with
// ROUNDOFF_LIMITED at an optimum on the boundary; that is reported, with
// converged = false, and the point is still the best found). A non-finite
// cost stops that start (FORCED_STOP). The problem is non-convex (bilinear):
// the result is a local optimum, reported with its projected-gradient norm.
//
// Differences from the thesis (Sec. 5.3: CasADi, direct multiple shooting,
// docs/interpretations.md#open-loop-optimum): single shooting with exact (matrix-exponential)
// propagation instead of an ODE integrator plus continuity constraints; the
// gradient is exact up to roundoff (no integrator error); the disturbance is
// piecewise polynomial on a chosen sub-grid instead of the exact load.
// See docs/baselines_open_loop_optimal.md.
//
// Compilation and scalar types: the NLopt calls are compiled once, in
// src/baseline/open_loop_optimal.cpp (component adastab::optimize, which
// links NLopt privately); no installed header includes <nlopt.hpp>.
// Scalar = double is instantiated there; float and long double instantiate
// from open_loop_optimal_impl.hpp and run through the same double-precision
// NLopt driver (NLopt works in double; cost and gradient are evaluated in
// Scalar), so every real Scalar works and links against adastab::optimize.
// OpenLoopResult::status is NLopt's nlopt_result code as an int (the values
// of <nlopt.h>: 1 SUCCESS ... 4 XTOL_REACHED, 5 MAXEVAL_REACHED, -1 FAILURE,
// -4 ROUNDOFF_LIMITED, -5 FORCED_STOP; status_name names it).
//
// Preconditions (checked by OpenLoopCost's constructor; names as in the
// struct fields): A square non-empty finite; B[j] n x n finite; B_u n x m (or
// empty); at least one of B, B_u; B.size() = B_u.cols() when both; B_z with n
// rows (or empty); Q n x n symmetric positive semidefinite; R empty or m x m
// symmetric positive semidefinite; x0 of size n; h finite > 0; intervals >= 1;
// substeps >= 1; disturbance n_d x (N s) or n_d x (N s + 1) (ZeroOrder),
// n_d x (N s + 1) (FirstOrder), empty when n_d = 0; u_lower, u_upper both
// empty or both of size m with u_lower < u_upper; every entry finite.
// @throws DimensionError for sizes, InvalidArgument for the rest (message
//         names the argument), from the constructor and from cost(),
//         cost_and_gradient() (U not m x N or not finite), solve (options,
//         u_start outside the box).
//
// make_open_loop_problem() builds the problem from LyapunovSwitching's
// argument list (plants::BilinearPlant: A, B, B_z, u_min, u_max, Q).
// OpenLoopOptimal<Scalar> replays an optimised sequence through the
// AdaptiveController interface (it ignores the state: open loop).
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <string>
#include <vector>

#include "adastab/control/adaptive_controller.hpp"
#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/discretize/zoh.hpp"

namespace adastab {
namespace baseline {

/// How the disturbance samples are continued between sub-grid points.
enum class DisturbanceHold {
  ZeroOrder,   ///< z(t) = z_i on [t_i, t_{i+1})
  FirstOrder,  ///< z(t) linear from z_i to z_{i+1}
};

/// How the exact gradient is evaluated (both exact; see the header comment).
enum class GradientMethod {
  Adjoint,      ///< one Frechet exponential per sub-interval (L(C, .)* = L(C', .))
  Directional,  ///< one Frechet exponential per sub-interval and control channel
};

/// Bilinear plant x' = A x + sum_j u_j (B_j x + B_u e_j) + B_z z, the
/// representation of LyapunovSwitching (Eq. (3.69)) plus an affine input.
template <typename Scalar>
struct BilinearPlant {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Matrix A;               ///< n x n
  std::vector<Matrix> B;  ///< B_j, n x n each; may be empty when B_u is given (active control)
  Matrix B_u;             ///< n x m affine (active) input; empty (no columns): none
  Matrix B_z;             ///< n x n_d disturbance input; empty (no columns): no disturbance
};

/// The open-loop problem (2.3) on a piecewise-constant control grid.
template <typename Scalar>
struct OpenLoopProblem {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  BilinearPlant<Scalar> plant;
  Matrix Q;                   ///< n x n, symmetric positive semidefinite
  Matrix R;                   ///< m x m symmetric positive semidefinite, or empty (no control cost)
  Vector x0;                  ///< initial state, size n
  Scalar h = Scalar(0);       ///< control interval (time unit of A)
  Eigen::Index intervals = 0; ///< N: horizon N h
  /// Disturbance samples z(i h / s), one column per sub-grid point (see hold).
  Matrix disturbance;
  DisturbanceHold hold = DisturbanceHold::ZeroOrder;
  int substeps = 1;           ///< s: disturbance sub-intervals per control interval
  Vector u_lower;             ///< size m, or empty: -1
  Vector u_upper;             ///< size m, or empty: +1
};

/// An OpenLoopProblem from a plant description with the fields A, B, B_z,
/// u_min, u_max, Q (plants::BilinearPlant, i.e. LyapunovSwitching's argument
/// list): the same bilinear plant, the box [u_min, u_max], the cost weight Q,
/// no R, no affine input. The arguments are validated later, by OpenLoopCost.
template <typename PlantLike>
OpenLoopProblem<typename PlantLike::Matrix::Scalar> make_open_loop_problem(
    const PlantLike& plant, const typename OpenLoopProblem<typename PlantLike::Matrix::Scalar>::Vector& x0,
    typename PlantLike::Matrix::Scalar h, Eigen::Index intervals,
    const typename OpenLoopProblem<typename PlantLike::Matrix::Scalar>::Matrix& disturbance,
    DisturbanceHold hold = DisturbanceHold::ZeroOrder, int substeps = 1) {
  OpenLoopProblem<typename PlantLike::Matrix::Scalar> pb;
  pb.plant.A = plant.A;
  pb.plant.B = plant.B;
  pb.plant.B_z = plant.B_z;
  pb.Q = plant.Q;
  pb.u_lower = plant.u_min;
  pb.u_upper = plant.u_max;
  pb.x0 = x0;
  pb.h = h;
  pb.intervals = intervals;
  pb.disturbance = disturbance;
  pb.hold = hold;
  pb.substeps = substeps;
  return pb;
}

/// Exact cost J(U) and its exact gradient for an OpenLoopProblem. U is m x N
/// (column k = u_k). Not thread-safe (caches the last forward sweep).
template <typename Scalar>
class OpenLoopCost {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Problem = OpenLoopProblem<Scalar>;

  /// Validates the problem and caches every u-independent term.
  /// @throws DimensionError, InvalidArgument (see the header comment).
  explicit OpenLoopCost(const Problem& problem);

  Eigen::Index state_size() const noexcept { return n_; }
  Eigen::Index input_size() const noexcept { return m_; }
  Eigen::Index intervals() const noexcept { return N_; }
  int substeps() const noexcept { return s_; }
  Scalar interval_length() const noexcept { return h_; }
  DisturbanceHold hold() const noexcept { return hold_; }
  const Vector& lower() const noexcept { return lo_; }
  const Vector& upper() const noexcept { return hi_; }
  /// Exponentials computed so far: of order 2p (cost) and 4p (gradient).
  long long small_exponentials() const noexcept { return n_small_; }
  long long large_exponentials() const noexcept { return n_large_; }

  /// J(U), Eq. (2.39) / (5.78). U: m x N, finite (need not be in the box).
  Scalar cost(const Eigen::Ref<const Matrix>& U);

  /// J(U) and dJ/dU (m x N, written to grad, which is resized; NaN when J is not finite).
  Scalar cost_and_gradient(const Eigen::Ref<const Matrix>& U, Matrix& grad,
                           GradientMethod method = GradientMethod::Adjoint);

  /// States x(t_i) at every sub-grid point, n x (N s + 1).
  Matrix states(const Eigen::Ref<const Matrix>& U);

  /// Cost of every sub-interval (N s values; their sum is J; the running
  /// cost of Fig. 5.41(a) is their cumulative sum).
  Vector interval_costs(const Eigen::Ref<const Matrix>& U);

 private:
  void setup(const Problem& pb);

  void check_u(const Eigen::Ref<const Matrix>& U) const;

  /// C_i = delta [[-G', sw Qxi], [0, G]] for sub-interval i and control u.
  void build_C(Eigen::Index i, const Eigen::Ref<const Vector>& u);

  void forward(const Eigen::Ref<const Matrix>& U);

  /// L(X, D): upper-right block of expm([[X, D], [0, X]]), D scaled by a power of two.
  void frechet(const Matrix& X, const Matrix& D, Matrix& out);

  void backward(const Eigen::Ref<const Matrix>& U, Matrix& grad, GradientMethod method);

  // problem
  Eigen::Index n_ = 0, m_ = 0, N_ = 0, K_ = 0, p_ = 0;
  int s_ = 1, a_ = 1;
  DisturbanceHold hold_ = DisturbanceHold::ZeroOrder;
  Scalar h_ = Scalar(0), delta_ = Scalar(0), target_ = Scalar(1), sw_ = Scalar(1);
  Matrix A_, Bu_, Q_, R_, g0_, g1_;
  std::vector<Matrix> B_;
  Vector x0_, lo_, hi_, cs_;
  bool has_r_ = false, has_bu_ = false, has_bilinear_ = true;
  // last forward sweep
  Matrix Ucache_, E12_, E22_, Zt_, X_;
  Vector Li_;
  Scalar J_ = Scalar(0);
  bool have_forward_ = false;
  // workspace
  Matrix G_, C_, E_, big_, Ebig_;
  long long n_small_ = 0, n_large_ = 0;
};

/// Bounded gradient algorithms of NLopt offered here.
enum class OpenLoopAlgorithm {
  Lbfgs,  ///< NLOPT_LD_LBFGS (default; limited memory, large N m)
  Mma,    ///< NLOPT_LD_MMA
  Ccsaq,  ///< NLOPT_LD_CCSAQ
  Slsqp,  ///< NLOPT_LD_SLSQP (dense quasi-Newton: small N m only)
};

struct OpenLoopOptions {
  OpenLoopAlgorithm algorithm = OpenLoopAlgorithm::Lbfgs;
  double xtol_rel = 1e-10;     ///< >= 0; NLopt relative step tolerance (0: off)
  double xtol_abs = 1e-12;     ///< >= 0; absolute step tolerance on every u_kj (0: off)
  double ftol_rel = 1e-13;     ///< >= 0; relative cost-change tolerance (0: off)
  int max_evaluations = 3000;  ///< >= 1 per start
  double max_seconds = 0;      ///< >= 0 per start (0: no limit)
  int multistart = 0;          ///< >= 0 extra random starts after u_start
  unsigned seed = 1;           ///< of the multistart draws
  int lbfgs_memory = 0;        ///< >= 0; LBFGS stored corrections (0: NLopt's default)
  GradientMethod gradient = GradientMethod::Adjoint;
};

template <typename Scalar>
struct OpenLoopResult {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Matrix u;                         ///< m x N, the best sequence found (in the box)
  Scalar cost = Scalar(0);          ///< J(u)
  int evaluations = 0;              ///< cost+gradient evaluations over all starts
  int status = -1;                 ///< NLopt's nlopt_result code of the start that found u (-1: FAILURE)
  std::string status_name;          ///< e.g. "XTOL_REACHED"
  /// status is SUCCESS, STOPVAL_REACHED, FTOL_REACHED or XTOL_REACHED
  /// (not MAXEVAL/MAXTIME_REACHED, ROUNDOFF_LIMITED, FORCED_STOP, a failure).
  bool converged = false;
  /// ||u - clip(u - dJ/du)||_inf: 0 at a KKT point of the box (units of u).
  Scalar projected_gradient_norm = Scalar(0);
  int starts = 0;                   ///< 1 + multistart
  int best_start = 0;               ///< index of the start that found u
  std::vector<Scalar> start_costs;  ///< best cost of every start
};

namespace detail {
namespace olo {

/// NLopt's nlopt_result codes used here (checked against <nlopt.h> in open_loop_optimal.cpp).
constexpr int kNloptFailure = -1;
constexpr int kNloptForcedStop = -5;

/// True for SUCCESS, STOPVAL_REACHED, FTOL_REACHED, XTOL_REACHED.
bool converged(int nlopt_code);
/// NLopt's name of a result code, e.g. "XTOL_REACHED".
const char* result_name(int nlopt_code);
/// Validates the options (the algorithm, the tolerances, the counts).
/// @throws InvalidArgument naming the option.
void check_options(const OpenLoopOptions& o);

/// Objective of nlopt_run: the cost of x, and the gradient into g when g is
/// not empty; setting stop = true ends the run (NLopt's FORCED_STOP).
using Objective = double (*)(const std::vector<double>& x, std::vector<double>& g, void* data, bool& stop);

/// One NLopt run of options.algorithm on the box [lb, ub] from x (x receives
/// NLopt's final point) with the stopping rules of `options`; returns the
/// nlopt_result code (a run that ends by an exception reports NLopt's
/// last_optimize_result; std::bad_alloc propagates). Double-only: defined in
/// src/baseline/open_loop_optimal.cpp, the one file that sees <nlopt.hpp>.
int nlopt_run(const OpenLoopOptions& options, const std::vector<double>& lb, const std::vector<double>& ub,
              std::vector<double>& x, Objective objective, void* data);

}  // namespace olo
}  // namespace detail

/// Minimises J over the box with NLopt from u_start (m x N in the box; empty:
/// the centre of the box), then from options.multistart random starts.
/// @throws InvalidArgument for bad options or u_start (DimensionError for its size).
template <typename Scalar>
OpenLoopResult<Scalar> solve_open_loop_optimal(
    OpenLoopCost<Scalar>& cost, const OpenLoopOptions& options = OpenLoopOptions(),
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& u_start =
        Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>());

/// Convenience overload: builds the OpenLoopCost of `problem`.
template <typename Scalar>
OpenLoopResult<Scalar> solve_open_loop_optimal(
    const OpenLoopProblem<Scalar>& problem, const OpenLoopOptions& options = OpenLoopOptions(),
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& u_start =
        Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>());

/// Replays a precomputed control sequence (open loop, Sec. 5.3 comparative
/// control 2). u(t) = U.col(k), k = floor(t / h + 1e-6): on the grid t_i = i h
/// this is k = round(t_i / h) = i (robust to roundoff in t_i), and when sampled
/// more finely it is the interval containing t (the optimised sequence is held
/// over [k h, (k+1) h)). t < 0 gives u_0; after the horizon (k >= N) the last
/// control u_{N-1} is held (phase "hold-last"). The state, disturbance and
/// parameters are ignored (their sizes only fix the interface a scenario
/// feeds). Never NaN (U is validated finite); update() does not allocate.
template <typename Scalar>
class OpenLoopOptimal final : public AdaptiveController<Scalar> {
  using Base = AdaptiveController<Scalar>;

 public:
  using typename Base::Input;
  using typename Base::Matrix;
  using typename Base::Vector;

  /// @param U                m x N sequence (finite, m >= 1, N >= 1)
  /// @param h                control interval, finite > 0
  /// @param state_size       n of the plant (the state is read by no one)
  /// @param disturbance_size, parameter_size  sizes of the ignored inputs (>= 0)
  /// @throws DimensionError (U empty, a negative size), InvalidArgument (non-finite U, h <= 0).
  OpenLoopOptimal(const Matrix& U, Scalar h, Eigen::Index state_size, Eigen::Index disturbance_size = 0,
                  Eigen::Index parameter_size = 0);

  const char* name() const noexcept override;
  const Matrix& sequence() const noexcept { return U_; }
  Scalar interval_length() const noexcept { return h_; }
  Eigen::Index intervals() const noexcept { return U_.cols(); }

  /// The sequence index used at time t (see the class comment).
  Eigen::Index interval_index(Scalar t) const noexcept;

 protected:
  void compute_control(const Input& in, Eigen::Ref<Vector> u) override;
  void fallback_control(const Input& in, Eigen::Ref<Vector> u) override;
  void do_reset() override;

 private:
  static Eigen::Index checked_size(const char* name, Eigen::Index v);
  static Eigen::Index checked_rows(const Matrix& U);
  Matrix U_;
  Scalar h_;
};

}  // namespace baseline
}  // namespace adastab

#include "adastab/baseline/open_loop_optimal_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace baseline {
extern template class OpenLoopCost<double>;
extern template OpenLoopResult<double> solve_open_loop_optimal<double>(OpenLoopCost<double>&, const OpenLoopOptions&,
                                                                       const Eigen::MatrixXd&);
extern template OpenLoopResult<double> solve_open_loop_optimal<double>(const OpenLoopProblem<double>&,
                                                                       const OpenLoopOptions&, const Eigen::MatrixXd&);
extern template class OpenLoopOptimal<double>;
}  // namespace baseline
}  // namespace adastab
