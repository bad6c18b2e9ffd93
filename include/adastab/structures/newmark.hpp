// adastab/structures/newmark.hpp -- implicit time stepping of a sparse
// structural model, the plant integrator of the 20-storey reference model
// (thesis Sec. 5.2; issue 7 items 1 and 7).
//
// Equation
// --------
//      M a + C v + K d = f(t),   d(0) = d0, v(0) = v0,
//
//  M, C, K sparse symmetric (M, C positive semidefinite, K positive
//  semidefinite) with K_eff below positive definite.
//
// Scheme
// ------
//  Newmark's method with gamma = 1/2, beta = 1/4 (average acceleration,
//  the trapezoidal rule): unconditionally stable, second-order accurate, no
//  numerical damping, and it conserves the energy (v'Mv + d'Kd)/2 of an
//  undamped free vibration exactly (N.M. Newmark, "A method of computation for
//  structural dynamics", J. Eng. Mech. Div. ASCE 85(EM3):67-94, 1959;
//  T.J.R. Hughes, "The Finite Element Method", Dover 2000, Sec. 9.1).
//  In increment form, with D = d_{n+1} - d_n:
//
//      K_eff D = f_{n+1} - K d_n + M ((4/h) v_n + a_n) + C v_n,
//      K_eff   = K + (2/h) C + (4/h^2) M,
//      a_{n+1} = (4/h^2) D - (4/h) v_n - a_n,
//      v_{n+1} = (2/h) D - v_n,
//      d_{n+1} = d_n + D.
//
//  K_eff is factorised ONCE (CHOLMOD supernodal LL', SparseCholesky) and the
//  factor is reused every step; a step costs three sparse matrix-vector
//  products and one pair of triangular solves and performs no heap
//  allocation (Eigen's or CHOLMOD's; tested). step(h, f) with a different h
//  refactorises K_eff (numeric only, the pattern is reused): allowed, counted
//  in factorisations(), and not allocation-free.
//
//  The initial acceleration is given (set_state(d0, v0, a0)) or computed from
//  the equation at t = 0 (set_state_from_load: a0 = M^-1 (f0 - C v0 - K d0),
//  which needs M positive definite unless the right-hand side is zero).
//
//  Outputs: with an output selector S (e.g. the 20 floor rows of
//  Frame2d::level_selector), S d, S v, S a are updated after every step.
//  All quantities are relative to the ground when f contains the ground
//  acceleration load (absolute acceleration = relative + x_g'').
//
// Preconditions (checked)
// -----------------------
//  M, C, K square, the same size n >= 1, finite, symmetric; h finite > 0;
//  every load vector of size n and finite; state vectors of size n and finite;
//  S with n columns.
//
// @throws adastab::DimensionError / InvalidArgument  a precondition above.
// @throws adastab::NumericalError  K_eff (or M, for the initial acceleration)
//         is not positive definite: the CHOLMOD factorisation fails.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <cmath>
#include <string>

#include "adastab/core/error.hpp"
#include "adastab/structures/modal.hpp"  // detail::require_sparse_symmetric
#include "adastab/structures/sparse_cholesky.hpp"

namespace adastab {
namespace structures {

class NewmarkAverageAcceleration {
 public:
  using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
  using Vector = Eigen::VectorXd;

  NewmarkAverageAcceleration(const SparseMatrix& M, const SparseMatrix& C, const SparseMatrix& K, double h)
      : M_(M), C_(C), K_(K) {
    detail::require_sparse_symmetric("M", M_);
    detail::require_sparse_symmetric("C", C_);
    detail::require_sparse_symmetric("K", K_);
    n_ = K_.rows();
    if (n_ == 0) throw DimensionError("K", "must not be empty");
    if (M_.rows() != n_) throw DimensionError("M", "must have the size of K");
    if (C_.rows() != n_) throw DimensionError("C", "must have the size of K");
    check_h(h);
    d_ = Vector::Zero(n_);
    v_ = Vector::Zero(n_);
    a_ = Vector::Zero(n_);
    rhs_ = Vector::Zero(n_);
    tmp_ = Vector::Zero(n_);
    delta_ = Vector::Zero(n_);
    set_h(h, true);
    // Warm-up solve: CHOLMOD allocates its solve workspace once, here.
    chol_.solve_into(rhs_, delta_);
  }

  NewmarkAverageAcceleration(const NewmarkAverageAcceleration&) = delete;
  NewmarkAverageAcceleration& operator=(const NewmarkAverageAcceleration&) = delete;

  Eigen::Index size() const noexcept { return n_; }
  double h() const noexcept { return h_; }
  double time() const noexcept { return t_; }
  long long steps() const noexcept { return steps_; }
  /// Numeric factorisations of K_eff so far (1 unless h changed).
  int factorisations() const noexcept { return factorisations_; }

  /// Rows of the output selector S (e.g. the floor rows); S d, S v, S a are
  /// then kept up to date after every step and every set_state.
  void set_output_selector(const SparseMatrix& S) {
    if (S.cols() != n_) throw DimensionError("S", "must have size() columns");
    S_ = S;
    yd_ = Vector::Zero(S_.rows());
    yv_ = Vector::Zero(S_.rows());
    ya_ = Vector::Zero(S_.rows());
    update_outputs();
  }

  /// State at time t0: displacement, velocity, acceleration.
  void set_state(const Eigen::Ref<const Vector>& d0, const Eigen::Ref<const Vector>& v0,
                 const Eigen::Ref<const Vector>& a0, double t0 = 0.0) {
    check_vec("d0", d0);
    check_vec("v0", v0);
    check_vec("a0", a0);
    if (!std::isfinite(t0)) throw InvalidArgument("t0", "must be finite");
    d_ = d0;
    v_ = v0;
    a_ = a0;
    t_ = t0;
    steps_ = 0;
    update_outputs();
  }

  /// State at time t0 from d0, v0 and the load f0 = f(t0): a0 from the
  /// equation of motion (M factorised once here, only when needed).
  void set_state_from_load(const Eigen::Ref<const Vector>& d0, const Eigen::Ref<const Vector>& v0,
                           const Eigen::Ref<const Vector>& f0, double t0 = 0.0) {
    check_vec("d0", d0);
    check_vec("v0", v0);
    check_vec("f0", f0);
    Vector r = f0 - C_ * v0 - K_ * d0;
    Vector a0 = Vector::Zero(n_);
    if (r.cwiseAbs().maxCoeff() > 0.0) {
      SparseCholesky mchol;
      mchol.factor(M_, "M (initial acceleration a0 = M^-1 (f0 - C v0 - K d0))");
      mchol.solve_into(r, a0);
    }
    set_state(d0, v0, a0, t0);
  }

  /// Zero state at t = 0.
  void reset() {
    d_.setZero();
    v_.setZero();
    a_.setZero();
    t_ = 0.0;
    steps_ = 0;
    update_outputs();
  }

  /// Advances (d, v, a) from t to t + h() under the load f_next = f(t + h()).
  void step(const Eigen::Ref<const Vector>& f_next) {
    if (f_next.size() != n_) throw DimensionError("f_next", "must have size() entries");
    if (!f_next.allFinite()) throw InvalidArgument("f_next", "must have finite entries");
    const double c4h = 4.0 / h_, c2h = 2.0 / h_, c4h2 = 4.0 / (h_ * h_);
    tmp_ = c4h * v_ + a_;
    rhs_.noalias() = M_ * tmp_;
    rhs_.noalias() += C_ * v_;
    rhs_.noalias() -= K_ * d_;
    rhs_ += f_next;
    chol_.solve_into(rhs_, delta_);
    a_ = c4h2 * delta_ - c4h * v_ - a_;
    v_ = c2h * delta_ - v_;
    d_ += delta_;
    t_ += h_;
    ++steps_;
    update_outputs();
  }

  /// As step(f_next) with step size h; a new h refactorises K_eff first.
  void step(double h, const Eigen::Ref<const Vector>& f_next) {
    check_h(h);
    if (h != h_) set_h(h, false);
    step(f_next);
  }

  const Vector& displacement() const noexcept { return d_; }
  const Vector& velocity() const noexcept { return v_; }
  const Vector& acceleration() const noexcept { return a_; }
  /// S d, S v, S a (empty without an output selector).
  const Vector& output_displacement() const noexcept { return yd_; }
  const Vector& output_velocity() const noexcept { return yv_; }
  const Vector& output_acceleration() const noexcept { return ya_; }

  /// (v'Mv + d'Kd) / 2 of the current state (allocation-free).
  double energy() {
    tmp_.noalias() = M_ * v_;
    double e = v_.dot(tmp_);
    tmp_.noalias() = K_ * d_;
    e += d_.dot(tmp_);
    return 0.5 * e;
  }

  /// CHOLMOD's count of live objects, for the allocation test.
  long long cholmod_malloc_count() { return chol_.cholmod_malloc_count(); }

 private:
  static void check_h(double h) {
    if (!(std::isfinite(h) && h > 0.0)) throw InvalidArgument("h", "must be finite and > 0");
  }
  void check_vec(const char* name, const Eigen::Ref<const Vector>& x) const {
    if (x.size() != n_) throw DimensionError(name, "must have size() entries");
    if (!x.allFinite()) throw InvalidArgument(name, "must have finite entries");
  }

  void set_h(double h, bool first) {
    // The sum keeps the union of the three patterns whatever h is (Eigen does
    // not prune zeros), so a change of h needs only a numeric refactorisation.
    SparseMatrix v = K_ + (2.0 / h) * C_ + (4.0 / (h * h)) * M_;
    v.makeCompressed();
    const std::string what = "the effective stiffness K + (2/h) C + (4/h^2) M";
    if (first || v.nonZeros() != keff_.nonZeros()) {
      chol_.factor(v, what);
    } else {
      chol_.refactor(v, what);
    }
    keff_ = v;
    h_ = h;
    ++factorisations_;
  }

  void update_outputs() {
    if (S_.rows() == 0) return;
    yd_.noalias() = S_ * d_;
    yv_.noalias() = S_ * v_;
    ya_.noalias() = S_ * a_;
  }

  SparseMatrix M_, C_, K_, keff_, S_;
  Eigen::Index n_ = 0;
  double h_ = 0.0, t_ = 0.0;
  long long steps_ = 0;
  int factorisations_ = 0;
  Vector d_, v_, a_, rhs_, tmp_, delta_, yd_, yv_, ya_;
  SparseCholesky chol_;
};

}  // namespace structures
}  // namespace adastab
