#pragma once
// adastab/baseline/open_loop_optimal_impl.hpp -- bodies of open_loop_optimal.hpp's templates.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>
#include <utility>
#include <vector>

#include "adastab/baseline/open_loop_optimal.hpp"
#include "adastab/control/adaptive_controller.hpp"
#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/discretize/zoh.hpp"

namespace adastab {
namespace baseline {

template <typename Scalar>
OpenLoopCost<Scalar>::OpenLoopCost(const Problem& problem) {
  setup(problem);
}

template <typename Scalar>
Scalar OpenLoopCost<Scalar>::cost(const Eigen::Ref<const Matrix>& U) {
  check_u(U);
  forward(U);
  return J_;
}

template <typename Scalar>
Scalar OpenLoopCost<Scalar>::cost_and_gradient(const Eigen::Ref<const Matrix>& U, Matrix& grad,
                                               GradientMethod method) {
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

template <typename Scalar>
auto OpenLoopCost<Scalar>::states(const Eigen::Ref<const Matrix>& U) -> Matrix {
  check_u(U);
  forward(U);
  return X_;
}

template <typename Scalar>
auto OpenLoopCost<Scalar>::interval_costs(const Eigen::Ref<const Matrix>& U) -> Vector {
  check_u(U);
  forward(U);
  return Li_;
}

template <typename Scalar>
void OpenLoopCost<Scalar>::setup(const Problem& pb) {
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

template <typename Scalar>
void OpenLoopCost<Scalar>::check_u(const Eigen::Ref<const Matrix>& U) const {
  require_size("U", U, m_, N_);
  require_finite("U", U);
}

template <typename Scalar>
void OpenLoopCost<Scalar>::build_C(Eigen::Index i, const Eigen::Ref<const Vector>& u) {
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

template <typename Scalar>
void OpenLoopCost<Scalar>::forward(const Eigen::Ref<const Matrix>& U) {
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

template <typename Scalar>
void OpenLoopCost<Scalar>::frechet(const Matrix& X, const Matrix& D, Matrix& out) {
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

template <typename Scalar>
void OpenLoopCost<Scalar>::backward(const Eigen::Ref<const Matrix>& U, Matrix& grad, GradientMethod method) {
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

namespace detail {
namespace olo {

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
double objective(const std::vector<double>& x, std::vector<double>& g, void* raw, bool& stop) {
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
      if (!std::isfinite(v)) {
        stop = true;  // NLopt's FORCED_STOP
        return J;
      }
  }
  if (!std::isfinite(J)) {
    stop = true;  // NLopt's FORCED_STOP
    return J;
  }
  if (J < d.best) {
    d.best = J;
    d.best_x = x;
  }
  return J;
}

}  // namespace olo
}  // namespace detail

template <typename Scalar>
OpenLoopResult<Scalar> solve_open_loop_optimal(
    OpenLoopCost<Scalar>& cost, const OpenLoopOptions& options,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& u_start) {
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
    data.best = std::numeric_limits<double>::infinity();
    data.best_x.clear();
    const int r = detail::olo::nlopt_run(options, lb, ub, x, &detail::olo::objective<Scalar>, &data);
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
    res.status = detail::olo::kNloptForcedStop;
  } else {
    res.u.resize(m, N);
    for (Eigen::Index k = 0; k < N; ++k)
      for (Eigen::Index j = 0; j < m; ++j) res.u(j, k) = static_cast<Scalar>(best_x[static_cast<std::size_t>(k * m + j)]);
    // Roundoff of the double -> Scalar round trip must not leave the box.
    for (Eigen::Index k = 0; k < N; ++k) res.u.col(k) = res.u.col(k).cwiseMax(lo).cwiseMin(hi);
  }
  res.status_name = detail::olo::result_name(res.status);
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

template <typename Scalar>
OpenLoopResult<Scalar> solve_open_loop_optimal(
    const OpenLoopProblem<Scalar>& problem, const OpenLoopOptions& options,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& u_start) {
  OpenLoopCost<Scalar> cost(problem);
  return solve_open_loop_optimal(cost, options, u_start);
}

template <typename Scalar>
OpenLoopOptimal<Scalar>::OpenLoopOptimal(const Matrix& U, Scalar h, Eigen::Index state_size,
                                         Eigen::Index disturbance_size, Eigen::Index parameter_size)
    : Base(checked_size("state_size", state_size), checked_rows(U), checked_size("disturbance_size", disturbance_size),
           checked_size("parameter_size", parameter_size)),
      U_(U),
      h_(h) {
  if (U.cols() < 1) throw DimensionError("U", "must have at least one column (N >= 1)");
  require_finite("U", U);
  require_positive("h", h);
}

template <typename Scalar>
const char* OpenLoopOptimal<Scalar>::name() const noexcept {
  return "OpenLoopOptimal";
}

template <typename Scalar>
Eigen::Index OpenLoopOptimal<Scalar>::interval_index(Scalar t) const noexcept {
  const Eigen::Index N = U_.cols();
  const double r = static_cast<double>(t) / static_cast<double>(h_) + 1e-6;
  if (!(r > 0)) return 0;  // also NaN
  if (r >= static_cast<double>(N)) return N - 1;
  return static_cast<Eigen::Index>(std::floor(r));
}

template <typename Scalar>
void OpenLoopOptimal<Scalar>::compute_control(const Input& in, Eigen::Ref<Vector> u) {
  const double r = static_cast<double>(in.time) / static_cast<double>(h_) + 1e-6;
  u = U_.col(interval_index(in.time));
  this->mutable_diagnostics().phase = r >= static_cast<double>(U_.cols()) ? "hold-last" : "replay";
}

template <typename Scalar>
void OpenLoopOptimal<Scalar>::fallback_control(const Input& in, Eigen::Ref<Vector> u) {
  u = U_.col(interval_index(in.time));
}

template <typename Scalar>
void OpenLoopOptimal<Scalar>::do_reset() {
  this->mutable_diagnostics().phase = "";
}

template <typename Scalar>
Eigen::Index OpenLoopOptimal<Scalar>::checked_size(const char* name, Eigen::Index v) {
  if (v < 0) throw DimensionError(name, "must be >= 0");
  return v;
}

template <typename Scalar>
Eigen::Index OpenLoopOptimal<Scalar>::checked_rows(const Matrix& U) {
  if (U.rows() < 1) throw DimensionError("U", "must have at least one row (m >= 1)");
  return U.rows();
}

}  // namespace baseline
}  // namespace adastab
