#pragma once
// adastab/baseline/optimal_passive_impl.hpp -- bodies of optimal_passive.hpp's templates.

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseLU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "adastab/baseline/optimal_passive.hpp"
#include "adastab/baseline/passive.hpp"
#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/linalg/lyapunov.hpp"
#include "adastab/linalg/schur.hpp"

namespace adastab {
namespace baseline {

namespace detail {

/// How an NLopt search of optimal_passive() ended.
struct NloptBoxOutcome {
  OptimisationStatus status = OptimisationStatus::Failed;
  int nlopt_code = 0;   ///< NLopt's nlopt_result code
  std::string message;  ///< what stopped the search
};

/// Objective of nlopt_minimise_box: the cost of x (must not throw).
using NloptBoxObjective = double (*)(const std::vector<double>& x, void* data);

/// Minimises objective(x, data) over [-1, 1]^x.size() with NLopt's
/// derivative-free `method` (LN_BOBYQA, LN_SBPLX or LN_COBYLA; the random
/// search is not NLopt's) from x, at most max_evaluations evaluations,
/// stopping at xtol_abs (every coordinate) or ftol_rel, initial step
/// initial_step; x receives NLopt's final point. Double-only: defined in
/// src/baseline/optimal_passive.cpp, the one file that sees <nlopt.hpp>.
NloptBoxOutcome nlopt_minimise_box(PassiveSearchMethod method, std::vector<double>& x, NloptBoxObjective objective,
                                   void* data, int max_evaluations, double xtol_abs, double ftol_rel,
                                   double initial_step);

/// Solves the Kronecker system X v = rhs of solve_lyapunov_kronecker by a
/// sparse LU: Eigen's SparseLU (COLAMD) for every Scalar but double; double
/// is the specialisation below (UMFPACK, src/baseline/optimal_passive.cpp).
/// @throws NotWellPosedError "A" when the factorisation fails, NumericalError
///         when the solve fails.
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, 1> kronecker_lu_solve(const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, int>& X,
                                                            const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& rhs) {
  Eigen::SparseLU<Eigen::SparseMatrix<Scalar, Eigen::ColMajor, int>, Eigen::COLAMDOrdering<int>> lu;
  lu.compute(X);
  if (lu.info() != Eigen::Success)
    throw NotWellPosedError("A", "gives a numerically singular Kronecker sum I (x) A' + A' (x) I "
                                 "(SparseLU factorisation failed: lambda_i + lambda_j ~ 0)");
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> v = lu.solve(rhs);
  if (lu.info() != Eigen::Success) throw NumericalError("SparseLU solve of the Kronecker system failed");
  return v;
}

/// UMFPACK (SuiteSparse) for double.
template <>
Eigen::VectorXd kronecker_lu_solve<double>(const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& X,
                                           const Eigen::VectorXd& rhs);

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

/// The objective handed to the NLopt driver: x in [-1, 1]^m (normalised),
/// data = PassiveSearchState<Scalar>*. Never throws.
template <typename Scalar>
double nlopt_objective(const std::vector<double>& x, void* data) {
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
  const Vector v = detail::kronecker_lu_solve<Scalar>(X, rhs);
  Matrix P = Eigen::Map<const Matrix>(v.data(), N, N);
  P = ((P + P.transpose()) / Scalar(2)).eval();
  const Scalar res = (A.transpose() * P + P * A + Q).norm() /
                     std::max(Scalar(2) * A.norm() * P.norm() + Q.norm(), std::numeric_limits<Scalar>::min());
  if (!(res <= std::sqrt(std::numeric_limits<Scalar>::epsilon())))
    throw NumericalError("sparse Kronecker Lyapunov solve: residual above sqrt(eps)", static_cast<double>(res));
  return P;
}

template <typename Scalar>
PassiveCost<Scalar>::PassiveCost(const Matrix& A, const std::vector<Matrix>& B, const Matrix& B_z,
                                 const Vector& u_min, const Vector& u_max, const Matrix& Q, const Options& options)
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

template <typename Scalar>
auto PassiveCost<Scalar>::physical(const Vector& uh) const -> Vector {
  return center_ + half_.cwiseProduct(uh);
}

template <typename Scalar>
auto PassiveCost<Scalar>::augmented_matrix(const Vector& u) const -> Matrix {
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

template <typename Scalar>
auto PassiveCost<Scalar>::lyapunov_solution(const Vector& u) const -> Matrix {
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

template <typename Scalar>
Scalar PassiveCost<Scalar>::operator()(const Vector& u) const {
  Scalar a;
  return evaluate(u, a);
}

template <typename Scalar>
Scalar PassiveCost<Scalar>::evaluate(const Vector& u, Scalar& abscissa) const {
  Matrix P;
  if (!solve(u, P, abscissa)) return std::numeric_limits<Scalar>::infinity();
  return criterion(P);
}

template <typename Scalar>
Scalar PassiveCost<Scalar>::criterion(const Matrix& P) const {
  if (opt_.criterion == PassiveCriterion::InitialState) return opt_.x0.dot(P * opt_.x0);
  return P.trace() / static_cast<Scalar>(N_);
}

template <typename Scalar>
bool PassiveCost<Scalar>::solve(const Vector& u, Matrix& P, Scalar& abscissa) const {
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

template <typename Scalar>
OptimalPassiveResult<Scalar> optimal_passive(
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& A,
    const std::vector<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& B,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& B_z,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& u_min, const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& u_max,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& Q,
    const OptimalPassiveOptions<Scalar>& options) {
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
    const unsigned dim = static_cast<unsigned>(m);
    std::vector<double> x(dim);
    for (unsigned i = 0; i < dim; ++i) x[i] = static_cast<double>(start(static_cast<Eigen::Index>(i)));
    // The start was evaluated above and counts against the cap.
    const detail::NloptBoxOutcome out = detail::nlopt_minimise_box(
        options.method, x, &detail::nlopt_objective<Scalar>, &st, std::max(options.max_evaluations - 1, 1),
        static_cast<double>(options.xtol_abs), static_cast<double>(options.ftol_rel),
        static_cast<double>(options.initial_step));
    r.status = out.status;
    r.nlopt_code = out.nlopt_code;
    r.message = out.message;
  }
  r.u0_normalised = st.best;
  r.u0 = cost.physical(st.best).cwiseMax(u_min).cwiseMin(u_max);
  r.cost = st.best_f;
  r.evaluations = st.evaluations;
  return r;
}

}  // namespace baseline
}  // namespace adastab
