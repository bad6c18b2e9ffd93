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

  NewmarkAverageAcceleration(const SparseMatrix& M, const SparseMatrix& C, const SparseMatrix& K, double h);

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
  void set_output_selector(const SparseMatrix& S);

  /// State at time t0: displacement, velocity, acceleration.
  void set_state(const Eigen::Ref<const Vector>& d0, const Eigen::Ref<const Vector>& v0,
                 const Eigen::Ref<const Vector>& a0, double t0 = 0.0);

  /// State at time t0 from d0, v0 and the load f0 = f(t0): a0 from the
  /// equation of motion (M factorised once here, only when needed).
  void set_state_from_load(const Eigen::Ref<const Vector>& d0, const Eigen::Ref<const Vector>& v0,
                           const Eigen::Ref<const Vector>& f0, double t0 = 0.0);

  /// Zero state at t = 0.
  void reset();

  /// Advances (d, v, a) from t to t + h() under the load f_next = f(t + h()).
  void step(const Eigen::Ref<const Vector>& f_next);

  /// As step(f_next) with step size h; a new h refactorises K_eff first.
  void step(double h, const Eigen::Ref<const Vector>& f_next);

  const Vector& displacement() const noexcept { return d_; }
  const Vector& velocity() const noexcept { return v_; }
  const Vector& acceleration() const noexcept { return a_; }
  /// S d, S v, S a (empty without an output selector).
  const Vector& output_displacement() const noexcept { return yd_; }
  const Vector& output_velocity() const noexcept { return yv_; }
  const Vector& output_acceleration() const noexcept { return ya_; }

  /// (v'Mv + d'Kd) / 2 of the current state (allocation-free).
  double energy();

  /// CHOLMOD's count of live objects, for the allocation test.
  long long cholmod_malloc_count();

 private:
  static void check_h(double h);
  void check_vec(const char* name, const Eigen::Ref<const Vector>& x) const;
  void set_h(double h, bool first);
  void update_outputs();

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
