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
// thesis-notes item 21): single shooting with exact (matrix-exponential)
// propagation instead of an ODE integrator plus continuity constraints; the
// gradient is exact up to roundoff (no integrator error); the disturbance is
// piecewise polynomial on a chosen sub-grid instead of the exact load.
// See docs/baselines_open_loop_optimal.md.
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
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <random>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>
#include <utility>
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
  explicit OpenLoopCost(const Problem& problem) { setup(problem); }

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
  Scalar cost(const Eigen::Ref<const Matrix>& U) {
    check_u(U);
    forward(U);
    return J_;
  }

  /// J(U) and dJ/dU (m x N, written to grad, which is resized; NaN when J is not finite).
  Scalar cost_and_gradient(const Eigen::Ref<const Matrix>& U, Matrix& grad,
                           GradientMethod method = GradientMethod::Adjoint) {
    check_u(U);
    forward(U);
    if (!std::isfinite(static_cast<double>(J_))) {
      // Overflowed trajectory: no meaningful gradient (and no inf into the scalings).
      grad.setConstant(m_, N_, std::numeric_limits<Scalar>::quiet_NaN());
      return J_;
    }
    grad.setZero(m_, N_);
    backward(U, grad, method);
    return J_;
  }

  /// States x(t_i) at every sub-grid point, n x (N s + 1).
  Matrix states(const Eigen::Ref<const Matrix>& U) {
    check_u(U);
    forward(U);
    return X_;
  }

  /// Cost of every sub-interval (N s values; their sum is J; the running
  /// cost of Fig. 5.41(a) is their cumulative sum).
  Vector interval_costs(const Eigen::Ref<const Matrix>& U) {
    check_u(U);
    forward(U);
    return Li_;
  }

 private:
  void setup(const Problem& pb) {
    const auto& pl = pb.plant;
    require_square("problem.plant.A", pl.A);
    require_finite("problem.plant.A", pl.A);
    n_ = pl.A.rows();
    const Eigen::Index mb = static_cast<Eigen::Index>(pl.B.size());
    const bool has_bu = pl.B_u.cols() > 0;
    if (mb == 0 && !has_bu)
      throw DimensionError("problem.plant.B", "must hold at least one B_j (or problem.plant.B_u must have columns)");
    m_ = mb > 0 ? mb : pl.B_u.cols();
    for (std::size_t j = 0; j < pl.B.size(); ++j) {
      const std::string nm = "problem.plant.B[" + std::to_string(j) + "]";
      require_size(nm.c_str(), pl.B[j], n_, n_);
      require_finite(nm.c_str(), pl.B[j]);
    }
    if (has_bu) {
      require_size("problem.plant.B_u", pl.B_u, n_, m_);
      require_finite("problem.plant.B_u", pl.B_u);
    }
    const Eigen::Index nd = pl.B_z.cols();
    if (nd > 0) {
      if (pl.B_z.rows() != n_)
        throw DimensionError("problem.plant.B_z", "must have n = " + std::to_string(n_) + " rows (is " +
                                                      ::adastab::detail::dims(pl.B_z.rows(), nd) + ")");
      require_finite("problem.plant.B_z", pl.B_z);
    }
    require_size("problem.Q", pb.Q, n_, n_);
    require_finite("problem.Q", pb.Q);
    require_positive_semidefinite("problem.Q", pb.Q);
    has_r_ = pb.R.size() > 0;
    if (has_r_) {
      require_size("problem.R", pb.R, m_, m_);
      require_finite("problem.R", pb.R);
      require_positive_semidefinite("problem.R", pb.R);
    }
    require_size("problem.x0", pb.x0, n_, 1);
    require_finite("problem.x0", pb.x0);
    require_positive("problem.h", pb.h);
    if (pb.intervals < 1) throw InvalidArgument("problem.intervals", "must be >= 1");
    if (pb.substeps < 1) throw InvalidArgument("problem.substeps", "must be >= 1");
    if (pb.hold != DisturbanceHold::ZeroOrder && pb.hold != DisturbanceHold::FirstOrder)
      throw InvalidArgument("problem.hold", "must be ZeroOrder or FirstOrder");
    N_ = pb.intervals;
    s_ = pb.substeps;
    hold_ = pb.hold;
    K_ = N_ * s_;
    h_ = pb.h;
    delta_ = h_ / Scalar(s_);
    if (!(delta_ > Scalar(0))) throw InvalidArgument("problem.h", "h / substeps underflows to 0");
    const bool foh = hold_ == DisturbanceHold::FirstOrder;
    if (nd > 0) {
      if (pb.disturbance.rows() != nd)
        throw DimensionError("problem.disturbance", "must have n_d = " + std::to_string(nd) +
                                                        " rows (problem.plant.B_z has n_d columns), is " +
                                                        ::adastab::detail::dims(pb.disturbance.rows(),
                                                                                pb.disturbance.cols()));
      const Eigen::Index c = pb.disturbance.cols();
      if (foh ? c != K_ + 1 : (c != K_ && c != K_ + 1))
        throw DimensionError("problem.disturbance",
                             std::string("must have ") +
                                 (foh ? std::to_string(K_ + 1) + " columns (FirstOrder: N s + 1)"
                                      : std::to_string(K_) + " or " + std::to_string(K_ + 1) +
                                            " columns (ZeroOrder: N s, a last one is ignored)") +
                                 ", is " + ::adastab::detail::dims(pb.disturbance.rows(), c));
      require_finite("problem.disturbance", pb.disturbance);
    } else if (pb.disturbance.rows() != 0) {
      throw DimensionError("problem.disturbance", "must be empty when problem.plant.B_z has no columns");
    }
    const bool lo_given = pb.u_lower.size() > 0, hi_given = pb.u_upper.size() > 0;
    if (lo_given || hi_given) {
      require_size("problem.u_lower", pb.u_lower, m_, 1);
      require_size("problem.u_upper", pb.u_upper, m_, 1);
      require_finite("problem.u_lower", pb.u_lower);
      require_finite("problem.u_upper", pb.u_upper);
      if (!(pb.u_upper.array() > pb.u_lower.array()).all())
        throw InvalidArgument("problem.u_upper", "must be > problem.u_lower componentwise");
      lo_ = pb.u_lower;
      hi_ = pb.u_upper;
    } else {
      lo_ = Vector::Constant(m_, Scalar(-1));
      hi_ = Vector::Constant(m_, Scalar(1));
    }

    // Cached, u-independent.
    A_ = pl.A;
    B_.resize(static_cast<std::size_t>(m_));
    for (Eigen::Index j = 0; j < m_; ++j)
      B_[static_cast<std::size_t>(j)] = mb > 0 ? pl.B[static_cast<std::size_t>(j)] : Matrix::Zero(n_, n_);
    has_bilinear_ = mb > 0;
    has_bu_ = has_bu;
    Bu_ = has_bu ? pl.B_u : Matrix::Zero(n_, m_);
    Q_ = (pb.Q + pb.Q.transpose()) / Scalar(2);
    R_ = has_r_ ? Matrix((pb.R + pb.R.transpose()) / Scalar(2)) : Matrix::Zero(m_, m_);
    x0_ = pb.x0;
    a_ = foh ? 2 : 1;
    p_ = n_ + a_;
    g0_ = Matrix::Zero(n_, K_);
    g1_ = Matrix::Zero(n_, foh ? K_ : 0);
    if (nd > 0) {
      g0_.noalias() = pl.B_z * pb.disturbance.leftCols(K_);
      if (foh)
        g1_.noalias() = pl.B_z * ((pb.disturbance.rightCols(K_) - pb.disturbance.leftCols(K_)) / delta_);
    }
    // Balancing targets from M at the centre of the box (fixed: the result
    // is mathematically independent of the scales, only rounding depends on them).
    Matrix Mc = A_;
    for (Eigen::Index j = 0; j < m_; ++j) Mc += ((lo_(j) + hi_(j)) / Scalar(2)) * B_[static_cast<std::size_t>(j)];
    using discretize::detail::l1_norm;
    using discretize::detail::pow2_downscale;
    const Scalar normM = l1_norm<Scalar>(Mc);
    target_ = std::max(normM, Scalar(1) / delta_);
    const Scalar umax = std::max(lo_.cwiseAbs().maxCoeff(), hi_.cwiseAbs().maxCoeff());
    const Scalar bu_norm = has_bu ? l1_norm<Scalar>(Bu_) * umax : Scalar(0);
    cs_.resize(K_);
    for (Eigen::Index i = 0; i < K_; ++i) {
      Scalar g = g0_.col(i).template lpNorm<1>() + bu_norm;
      if (foh) g = std::max(g, g1_.col(i).template lpNorm<1>());
      cs_(i) = Scalar(1) / pow2_downscale(g, target_);
    }
    sw_ = pow2_downscale(l1_norm<Scalar>(Q_), target_);

    E12_.resize(p_, K_ * p_);
    E22_.resize(p_, K_ * p_);
    Zt_.resize(p_, K_);
    X_.resize(n_, K_ + 1);
    Li_.resize(K_);
    C_.resize(2 * p_, 2 * p_);
    big_.resize(4 * p_, 4 * p_);
    have_forward_ = false;
  }

  void check_u(const Eigen::Ref<const Matrix>& U) const {
    require_size("U", U, m_, N_);
    require_finite("U", U);
  }

  /// C_i = delta [[-G', sw Qxi], [0, G]] for sub-interval i and control u.
  void build_C(Eigen::Index i, const Eigen::Ref<const Vector>& u) {
    const Eigen::Index p = p_, n = n_;
    G_.setZero(p, p);
    G_.topLeftCorner(n, n) = A_;
    if (has_bilinear_)
      for (Eigen::Index j = 0; j < m_; ++j) G_.topLeftCorner(n, n) += u(j) * B_[static_cast<std::size_t>(j)];
    const Scalar c = cs_(i);
    G_.col(n).head(n) = g0_.col(i) / c;
    if (has_bu_) G_.col(n).head(n).noalias() += (Bu_ * u) / c;
    if (a_ == 2) {
      G_.col(n + 1).head(n) = g1_.col(i) / c;
      G_(n + 1, n) = Scalar(1);
    }
    C_.setZero();
    C_.topLeftCorner(p, p) = -delta_ * G_.transpose();
    C_.block(0, p, n, n) = (delta_ * sw_) * Q_;
    C_.bottomRightCorner(p, p) = delta_ * G_;
  }

  void forward(const Eigen::Ref<const Matrix>& U) {
    if (have_forward_ && Ucache_.rows() == U.rows() && Ucache_.cols() == U.cols() && Ucache_ == U) return;
    have_forward_ = false;
    const Eigen::Index p = p_, n = n_;
    X_.col(0) = x0_;
    Scalar J = Scalar(0);
    Vector zt(p);
    for (Eigen::Index i = 0; i < K_; ++i) {
      const Eigen::Index k = i / s_;
      build_C(i, U.col(k));
      E_ = C_.exp();
      ++n_small_;
      E12_.middleCols(i * p, p) = E_.topRightCorner(p, p);
      E22_.middleCols(i * p, p) = E_.bottomRightCorner(p, p);
      zt.setZero();
      zt.head(n) = X_.col(i);
      zt(n) = cs_(i);
      Zt_.col(i) = zt;
      const Vector a = E_.bottomRightCorner(p, p) * zt;  // xi(t_{i+1})
      const Vector b = E_.topRightCorner(p, p) * zt;
      Scalar l = a.dot(b) / sw_;
      if (has_r_) l += delta_ * U.col(k).dot(R_ * U.col(k));
      Li_(i) = l;
      J += l;
      X_.col(i + 1) = a.head(n);
    }
    J_ = J;
    Ucache_ = U;
    have_forward_ = true;
  }

  /// L(X, D): upper-right block of expm([[X, D], [0, X]]), D scaled by a power of two.
  void frechet(const Matrix& X, const Matrix& D, Matrix& out) {
    using discretize::detail::l1_norm;
    using discretize::detail::pow2_downscale;
    const Eigen::Index q = X.rows();
    const Scalar nx = l1_norm<Scalar>(X);
    const Scalar sigma = pow2_downscale(l1_norm<Scalar>(D), nx > Scalar(0) ? nx : Scalar(1));
    big_.setZero();
    big_.topLeftCorner(q, q) = X;
    big_.topRightCorner(q, q) = sigma * D;
    big_.bottomRightCorner(q, q) = X;
    Ebig_ = big_.exp();
    ++n_large_;
    out = Ebig_.topRightCorner(q, q) / sigma;
  }

  void backward(const Eigen::Ref<const Matrix>& U, Matrix& grad, GradientMethod method) {
    const Eigen::Index p = p_, n = n_;
    Vector lambda = Vector::Zero(n);
    Vector lt(p), a(p), b(p);
    Matrix S(2 * p, 2 * p), Y(2 * p, 2 * p), D(p, p), dC(2 * p, 2 * p), Gj(p, p);
    Matrix Ct;
    for (Eigen::Index i = K_ - 1; i >= 0; --i) {
      const Eigen::Index k = i / s_;
      const auto u = U.col(k);
      const auto E12 = E12_.middleCols(i * p, p);
      const auto E22 = E22_.middleCols(i * p, p);
      const auto zt = Zt_.col(i);
      a.noalias() = E22 * zt;
      b.noalias() = E12 * zt;
      lt.setZero();
      lt.head(n) = lambda;
      S.setZero();
      S.topRightCorner(p, p).noalias() = (a / sw_) * zt.transpose();
      S.bottomRightCorner(p, p).noalias() = (b / sw_ + lt) * zt.transpose();
      const bool active = S.cwiseAbs().maxCoeff() > Scalar(0);
      build_C(i, u);
      const Scalar c = cs_(i);
      if (active && method == GradientMethod::Adjoint) {
        Ct = C_.transpose();
        frechet(Ct, S, Y);
        D = Y.bottomRightCorner(p, p) - Y.topLeftCorner(p, p).transpose();
        for (Eigen::Index j = 0; j < m_; ++j) {
          Scalar gj = Scalar(0);
          if (has_bilinear_)
            gj += (B_[static_cast<std::size_t>(j)].array() * D.topLeftCorner(n, n).array()).sum();
          if (has_bu_) gj += Bu_.col(j).dot(D.col(n).head(n)) / c;
          grad(j, k) += delta_ * gj;
        }
      } else if (active) {
        for (Eigen::Index j = 0; j < m_; ++j) {
          Gj.setZero();
          Gj.topLeftCorner(n, n) = B_[static_cast<std::size_t>(j)];
          if (has_bu_) Gj.col(n).head(n) = Bu_.col(j) / c;
          dC.setZero();
          dC.topLeftCorner(p, p) = -delta_ * Gj.transpose();
          dC.bottomRightCorner(p, p) = delta_ * Gj;
          frechet(C_, dC, Y);
          grad(j, k) += (Y.array() * S.array()).sum();
        }
      }
      if (has_r_) grad.col(k).noalias() += (Scalar(2) * delta_) * (R_ * u);
      // lambda_i = [(E22' E12 + E12' E22) zt / sw + E22' lt]_{0:n}
      Vector nl = (E22.transpose() * b + E12.transpose() * a) / sw_;
      nl.noalias() += E22.transpose() * lt;
      lambda = nl.head(n);
    }
  }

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
  nlopt::result status = nlopt::FAILURE;  ///< NLopt status of the start that found u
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

inline nlopt::algorithm to_nlopt(OpenLoopAlgorithm a) {
  switch (a) {
    case OpenLoopAlgorithm::Lbfgs: return nlopt::LD_LBFGS;
    case OpenLoopAlgorithm::Mma: return nlopt::LD_MMA;
    case OpenLoopAlgorithm::Ccsaq: return nlopt::LD_CCSAQ;
    case OpenLoopAlgorithm::Slsqp: return nlopt::LD_SLSQP;
  }
  throw InvalidArgument("options.algorithm", "is not one of the OpenLoopAlgorithm values");
}

inline bool converged(nlopt::result r) {
  return r == nlopt::SUCCESS || r == nlopt::STOPVAL_REACHED || r == nlopt::FTOL_REACHED ||
         r == nlopt::XTOL_REACHED;
}

inline void check_options(const OpenLoopOptions& o) {
  to_nlopt(o.algorithm);
  auto nonneg = [](const char* name, double v) {
    if (!(std::isfinite(v) && v >= 0)) throw InvalidArgument(name, "must be finite and >= 0");
  };
  nonneg("options.xtol_rel", o.xtol_rel);
  nonneg("options.xtol_abs", o.xtol_abs);
  nonneg("options.ftol_rel", o.ftol_rel);
  nonneg("options.max_seconds", o.max_seconds);
  if (o.max_evaluations < 1) throw InvalidArgument("options.max_evaluations", "must be >= 1");
  if (o.multistart < 0) throw InvalidArgument("options.multistart", "must be >= 0");
  if (o.lbfgs_memory < 0) throw InvalidArgument("options.lbfgs_memory", "must be >= 0");
}

template <typename Scalar>
struct ObjectiveData {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  OpenLoopCost<Scalar>* cost = nullptr;
  GradientMethod method = GradientMethod::Adjoint;
  Matrix U, grad;
  int evaluations = 0;
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_x;
};

template <typename Scalar>
double objective(const std::vector<double>& x, std::vector<double>& g, void* raw) {
  auto& d = *static_cast<ObjectiveData<Scalar>*>(raw);
  const Eigen::Index m = d.cost->input_size(), N = d.cost->intervals();
  for (Eigen::Index k = 0; k < N; ++k)
    for (Eigen::Index j = 0; j < m; ++j) d.U(j, k) = static_cast<Scalar>(x[static_cast<std::size_t>(k * m + j)]);
  ++d.evaluations;
  double J;
  if (g.empty()) {
    J = static_cast<double>(d.cost->cost(d.U));
  } else {
    J = static_cast<double>(d.cost->cost_and_gradient(d.U, d.grad, d.method));
    for (Eigen::Index k = 0; k < N; ++k)
      for (Eigen::Index j = 0; j < m; ++j) g[static_cast<std::size_t>(k * m + j)] = static_cast<double>(d.grad(j, k));
    for (double v : g)
      if (!std::isfinite(v)) throw nlopt::forced_stop();
  }
  if (!std::isfinite(J)) throw nlopt::forced_stop();
  if (J < d.best) {
    d.best = J;
    d.best_x = x;
  }
  return J;
}

}  // namespace olo
}  // namespace detail

/// Minimises J over the box with NLopt from u_start (m x N in the box; empty:
/// the centre of the box), then from options.multistart random starts.
/// @throws InvalidArgument for bad options or u_start (DimensionError for its size).
template <typename Scalar>
OpenLoopResult<Scalar> solve_open_loop_optimal(
    OpenLoopCost<Scalar>& cost, const OpenLoopOptions& options = OpenLoopOptions(),
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& u_start =
        Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>()) {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  detail::olo::check_options(options);
  const Eigen::Index m = cost.input_size(), N = cost.intervals();
  const std::size_t dim = static_cast<std::size_t>(m * N);
  const auto& lo = cost.lower();
  const auto& hi = cost.upper();
  Matrix U0;
  if (u_start.size() == 0) {
    U0 = ((lo + hi) / Scalar(2)).replicate(1, N);
  } else {
    require_size("u_start", u_start, m, N);
    require_finite("u_start", u_start);
    for (Eigen::Index k = 0; k < N; ++k)
      if ((u_start.col(k).array() < lo.array()).any() || (u_start.col(k).array() > hi.array()).any())
        throw InvalidArgument("u_start", "must lie in the box [u_lower, u_upper] (column " + std::to_string(k) + ")");
    U0 = u_start;
  }
  std::vector<double> lb(dim), ub(dim);
  for (Eigen::Index k = 0; k < N; ++k)
    for (Eigen::Index j = 0; j < m; ++j) {
      lb[static_cast<std::size_t>(k * m + j)] = static_cast<double>(lo(j));
      ub[static_cast<std::size_t>(k * m + j)] = static_cast<double>(hi(j));
    }

  OpenLoopResult<Scalar> res;
  res.starts = 1 + options.multistart;
  detail::olo::ObjectiveData<Scalar> data;
  data.cost = &cost;
  data.method = options.gradient;
  data.U.resize(m, N);
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_x;
  for (int st = 0; st < res.starts; ++st) {
    std::vector<double> x(dim);
    if (st == 0) {
      for (Eigen::Index k = 0; k < N; ++k)
        for (Eigen::Index j = 0; j < m; ++j) x[static_cast<std::size_t>(k * m + j)] = static_cast<double>(U0(j, k));
    } else {
      for (std::size_t q = 0; q < dim; ++q) x[q] = lb[q] + uni(rng) * (ub[q] - lb[q]);
    }
    nlopt::opt o(detail::olo::to_nlopt(options.algorithm), static_cast<unsigned>(dim));
    o.set_lower_bounds(lb);
    o.set_upper_bounds(ub);
    o.set_min_objective(&detail::olo::objective<Scalar>, &data);
    o.set_xtol_rel(options.xtol_rel);
    if (options.xtol_abs > 0) o.set_xtol_abs(options.xtol_abs);
    o.set_ftol_rel(options.ftol_rel);
    o.set_maxeval(options.max_evaluations);
    if (options.max_seconds > 0) o.set_maxtime(options.max_seconds);
    if (options.algorithm == OpenLoopAlgorithm::Lbfgs && options.lbfgs_memory > 0)
      o.set_vector_storage(static_cast<unsigned>(options.lbfgs_memory));
    data.best = std::numeric_limits<double>::infinity();
    data.best_x.clear();
    double f = 0;
    nlopt::result r;
    try {
      r = o.optimize(x, f);
    } catch (const std::bad_alloc&) {
      throw;
    } catch (const std::exception&) {
      // NLopt sets the status before throwing (roundoff-limited, forced stop, failure).
      r = o.last_optimize_result();
    }
    res.start_costs.push_back(static_cast<Scalar>(data.best));
    if (!data.best_x.empty() && data.best < best) {
      best = data.best;
      best_x = data.best_x;
      res.status = r;
      res.best_start = st;
    }
  }
  res.evaluations = data.evaluations;
  if (best_x.empty()) {
    // Not one finite evaluation: report the start point.
    res.u = U0;
    res.cost = cost.cost(U0);
    res.status = nlopt::FORCED_STOP;
  } else {
    res.u.resize(m, N);
    for (Eigen::Index k = 0; k < N; ++k)
      for (Eigen::Index j = 0; j < m; ++j) res.u(j, k) = static_cast<Scalar>(best_x[static_cast<std::size_t>(k * m + j)]);
    // Roundoff of the double -> Scalar round trip must not leave the box.
    for (Eigen::Index k = 0; k < N; ++k) res.u.col(k) = res.u.col(k).cwiseMax(lo).cwiseMin(hi);
  }
  res.status_name = nlopt_result_to_string(static_cast<nlopt_result>(res.status));
  res.converged = detail::olo::converged(res.status);
  Matrix g;
  res.cost = cost.cost_and_gradient(res.u, g, options.gradient);
  Scalar pg = Scalar(0);
  for (Eigen::Index k = 0; k < N; ++k)
    for (Eigen::Index j = 0; j < m; ++j) {
      const Scalar v = res.u(j, k) - std::min(std::max(res.u(j, k) - g(j, k), lo(j)), hi(j));
      pg = std::max(pg, std::abs(v));
    }
  res.projected_gradient_norm = pg;
  return res;
}

/// Convenience overload: builds the OpenLoopCost of `problem`.
template <typename Scalar>
OpenLoopResult<Scalar> solve_open_loop_optimal(
    const OpenLoopProblem<Scalar>& problem, const OpenLoopOptions& options = OpenLoopOptions(),
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& u_start =
        Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>()) {
  OpenLoopCost<Scalar> cost(problem);
  return solve_open_loop_optimal(cost, options, u_start);
}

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
                  Eigen::Index parameter_size = 0)
      : Base(checked_size("state_size", state_size), checked_rows(U), checked_size("disturbance_size", disturbance_size),
             checked_size("parameter_size", parameter_size)),
        U_(U),
        h_(h) {
    if (U.cols() < 1) throw DimensionError("U", "must have at least one column (N >= 1)");
    require_finite("U", U);
    require_positive("h", h);
  }

  const char* name() const noexcept override { return "OpenLoopOptimal"; }
  const Matrix& sequence() const noexcept { return U_; }
  Scalar interval_length() const noexcept { return h_; }
  Eigen::Index intervals() const noexcept { return U_.cols(); }

  /// The sequence index used at time t (see the class comment).
  Eigen::Index interval_index(Scalar t) const noexcept {
    const Eigen::Index N = U_.cols();
    const double r = static_cast<double>(t) / static_cast<double>(h_) + 1e-6;
    if (!(r > 0)) return 0;  // also NaN
    if (r >= static_cast<double>(N)) return N - 1;
    return static_cast<Eigen::Index>(std::floor(r));
  }

 protected:
  void compute_control(const Input& in, Eigen::Ref<Vector> u) override {
    const double r = static_cast<double>(in.time) / static_cast<double>(h_) + 1e-6;
    u = U_.col(interval_index(in.time));
    this->mutable_diagnostics().phase = r >= static_cast<double>(U_.cols()) ? "hold-last" : "replay";
  }
  void fallback_control(const Input& in, Eigen::Ref<Vector> u) override { u = U_.col(interval_index(in.time)); }
  void do_reset() override { this->mutable_diagnostics().phase = ""; }

 private:
  static Eigen::Index checked_size(const char* name, Eigen::Index v) {
    if (v < 0) throw DimensionError(name, "must be >= 0");
    return v;
  }
  static Eigen::Index checked_rows(const Matrix& U) {
    if (U.rows() < 1) throw DimensionError("U", "must have at least one row (m >= 1)");
    return U.rows();
  }
  Matrix U_;
  Scalar h_;
};

}  // namespace baseline
}  // namespace adastab
