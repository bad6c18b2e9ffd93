// adastab/plants/building20_rm_plant.hpp -- the finite-element reference
// model (RM, structures/benchmark20_frame.hpp) with its hydraulic actuators
// as a simulation-engine plant (simulate/plant.hpp): the "real structure" of
// thesis Sec. 5.2 (Algorithm 5.2), stepped by an implicit scheme inside
// advance(). docs/plant_building20.md has the measured accuracy and speed.
//
// Model
// -----
//  Frame (n free DOFs, displacements d relative to the ground):
//      M d'' + C d' + K d = p_g x_g''(t) + B_a f_a(t),
//  p_g the ground-acceleration load, B_a (n x nf) the storey actuator
//  distribution (one actuator force per column line, Frame2d::
//  storey_force_matrix: B_a = 6 S' Z1' for the benchmark's six joints per
//  floor, the frame counterpart of 6 Z2 f_a), S (nf x n) the floor selector
//  (mean ux of a floor's joints). Actuators (5.36)/(5.40) on the frame's
//  drifts delta = Z1 S d:
//      f_a' = a1 (u - delta) - a2 delta' - a3 f_a.
//  Plant interface (the SM's layout, plants/building20.hpp):
//      state  x = [S d; S v; f_a / s]  (3 nf = 60; s = options.force_unit, MN by
//             default as the SM's; the frame's own d, v, a are internal),
//      input  u  (nf) stroke commands, held over the sample,
//      disturbance z = x_g'' (1), first-order held between z_begin and z_end,
//      output y = S a + x_g''  (nf): the absolute floor accelerations.
//
// Time stepping (each advance = `substeps` equal substeps of tau = h / substeps)
// ------------------------------------------------------------------------
//  Structure: Newmark average acceleration (trapezoidal rule; unconditionally
//  stable, second order, no numerical damping; structures/newmark.hpp has the
//  increment form used here). Actuators: the linear ODE integrated EXACTLY
//  over the substep for u held and the drift linear in time between
//  delta_n and delta_{n+1} (which is what the trapezoidal rule assumes of d:
//  the mean drift velocity is (delta_{n+1} - delta_n)/tau), so the stiff
//  actuator mode (a3 tau = 16 at tau = 10 ms) is neither unstable nor rings:
//      f_a(n+1) = E f_a(n) + a1 phi1 (u - delta_n) - gamma (delta_{n+1} - delta_n),
//      E = e^{-a3 tau}, phi1 = (1 - E)/a3, phi2 = tau/a3 - (1 - E)/a3^2,
//      gamma = (a1 phi2 + a2 phi1) / tau.
//  f_a(n+1) depends on the unknown d_{n+1}; substituted into the Newmark
//  equation at t_{n+1} it gives ONE monolithic linear system per substep,
//      (K + (2/tau) C + (4/tau^2) M + gamma B_a Z1 S) D = r_n,
//      r_n = M((4/tau) v_n + a_n) + C v_n - K d_n + p_g x_g''(t_{n+1})
//            + B_a (E f_a(n) + a1 phi1 (u - delta_n)),
//  whose matrix is symmetric positive definite (B_a Z1 S = 6 S' Z1' Z1 S is a
//  spring between adjacent floors) and is factorised ONCE by CHOLMOD per
//  substep length; a substep costs four sparse matrix-vector products and one
//  solve, and performs no heap allocation (structures/sparse_cholesky.hpp).
//  The coupling is exact within the scheme (no staggering lag, unlike the
//  thesis' ANSYS-MATLAB exchange of Algorithm 5.2, which integrated the
//  actuators after the structure over each sample). a_{n+1} satisfies the
//  equation of motion at t_{n+1}, so the output accelerations are consistent.
//  What the trapezoidal rule does NOT resolve is the fast actuator transient
//  inside a substep: the structure sees the force through its end values
//  (the impulse of a force that jumps at a sample instant is under-counted
//  by half a substep); substeps > 1 shrink this (docs: measured against the
//  exact ZOH of an equivalent shear building).
//  Cost integral (the engine's state_cost): int x'Q x over each substep by
//  the trapezoidal rule on the reduced state x (second order, the scheme's
//  own order; Q = cost_Q(), e.g. Eq. (5.49)).
//
// State resets (Plant::set_state)
// -------------------------------
//  The 60-vector does not determine the frame's 2553 DOFs. set_state(0) puts
//  the frame at rest (the thesis' (5.57)); a non-zero x is lifted by static
//  condensation: d = K^-1 S' (S K^-1 S')^-1 q (the frame deflected by floor
//  loads only, which reproduces S d = q exactly), v likewise from q', f_a
//  from x, a from the equation of motion with x_g'' = 0 (factorises K and M
//  once per lift: allowed at an event, not in the stepping loop).
//
// Preconditions (checked; names as below)
// ---------------------------------------
//  M, C, K sparse symmetric, the same size n >= 1, finite; S nf x n with
//  nf >= 1, B_a n x nf, p_g of size n, all finite; B_a Z1 S symmetric
//  (relative 1e-10: B_a proportional to S' Z1', which the benchmark's maps
//  are); actuator parameters valid; substeps >= 1; h > 0.
// @throws adastab::DimensionError / InvalidArgument a precondition above.
// @throws adastab::NumericalError the coupled effective stiffness (or K, M
//         when lifting a state) is not positive definite.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "adastab/core/error.hpp"
#include "adastab/plants/building20.hpp"
#include "adastab/simulate/plant.hpp"
#include "adastab/structures/benchmark20_frame.hpp"
#include "adastab/structures/modal.hpp"
#include "adastab/structures/sparse_cholesky.hpp"

namespace adastab {
namespace plants {

/// The frame's matrices and maps (see the header comment).
struct ActuatedFrameModel {
  using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
  SparseMatrix M, C, K;        ///< n x n
  SparseMatrix floor_selector; ///< S: nf x n
  SparseMatrix actuator_matrix;///< B_a: n x nf (force of ONE actuator per column; includes the count)
  Eigen::VectorXd ground_load; ///< p_g (n)
};

struct ActuatedFramePlantOptions {
  int substeps = 4;          ///< Newmark substeps per advance (docs/plant_building20.md: accuracy)
  double force_unit = 1.0e6; ///< unit of the force states [N], as Building20Model::force_unit
};

class ActuatedFramePlant final : public simulate::Plant<double> {
  using Base = simulate::Plant<double>;

 public:
  using SparseMatrix = ActuatedFrameModel::SparseMatrix;
  using typename Base::ConstRef;
  using typename Base::Matrix;
  using typename Base::Vector;

  /// @throws DimensionError, InvalidArgument (see the header comment).
  ActuatedFramePlant(ActuatedFrameModel model, const HydraulicActuatorParameters& actuator,
                     const ActuatedFramePlantOptions& options = {})
      : Base(3 * checked_floors(model), model.floor_selector.rows(), 1, model.floor_selector.rows()),
        m_(std::move(model)),
        act_(actuator),
        opt_(options) {
    act_.validate();
    if (opt_.substeps < 1) throw InvalidArgument("options.substeps", "must be >= 1");
    if (!(std::isfinite(opt_.force_unit) && opt_.force_unit > 0))
      throw InvalidArgument("options.force_unit", "must be finite and > 0");
    structures::detail::require_sparse_symmetric("model.M", m_.M);
    structures::detail::require_sparse_symmetric("model.C", m_.C);
    structures::detail::require_sparse_symmetric("model.K", m_.K);
    n_ = m_.K.rows();
    nf_ = m_.floor_selector.rows();
    if (n_ < 1) throw DimensionError("model.K", "must not be empty");
    if (m_.M.rows() != n_) throw DimensionError("model.M", "must have the size of K");
    if (m_.C.rows() != n_) throw DimensionError("model.C", "must have the size of K");
    if (m_.floor_selector.cols() != n_) throw DimensionError("model.floor_selector", "must have n columns");
    if (m_.actuator_matrix.rows() != n_ || m_.actuator_matrix.cols() != nf_)
      throw DimensionError("model.actuator_matrix", "must be n x floors");
    if (m_.ground_load.size() != n_) throw DimensionError("model.ground_load", "must have n entries");
    if (!m_.ground_load.allFinite()) throw InvalidArgument("model.ground_load", "must be finite");
    auto finite = [](const SparseMatrix& A) {
      for (int k = 0; k < A.outerSize(); ++k)
        for (SparseMatrix::InnerIterator it(A, k); it; ++it)
          if (!std::isfinite(it.value())) return false;
      return true;
    };
    if (!finite(m_.floor_selector)) throw InvalidArgument("model.floor_selector", "must be finite");
    if (!finite(m_.actuator_matrix)) throw InvalidArgument("model.actuator_matrix", "must be finite");
    // Z1 S (drifts from DOFs) and the actuator coupling G = B_a Z1 S.
    SparseMatrix Z1(nf_, nf_);
    {
      std::vector<Eigen::Triplet<double, int>> t;
      for (Eigen::Index k = 0; k < nf_; ++k) {
        t.emplace_back(int(k), int(k), 1.0);
        if (k > 0) t.emplace_back(int(k), int(k - 1), -1.0);
      }
      Z1.setFromTriplets(t.begin(), t.end());
    }
    Z1S_ = (Z1 * m_.floor_selector).pruned();
    Z1S_.makeCompressed();
    G_ = (m_.actuator_matrix * Z1S_).pruned();
    G_.makeCompressed();
    const SparseMatrix Gt = G_.transpose();
    const double gn = G_.norm();
    if (!(gn > 0.0) || (G_ - Gt).norm() > 1e-10 * gn)
      throw InvalidArgument("model.actuator_matrix",
                            "B_a Z1 S must be symmetric and non-zero (B_a proportional to S' Z1'): the "
                            "actuators must act on the drifts they are driven by");
    d_ = v_ = a_ = rhs_ = tmp_ = D_ = Vector::Zero(n_);
    fa_ = delta_ = delta_new_ = cfa_ = Vector::Zero(nf_);
    xr_ = x_end_ = Vector::Zero(3 * nf_);
    Qx_ = Vector::Zero(3 * nf_);
  }

  const char* name() const noexcept override { return "building20 RM (FE frame + actuators)"; }
  bool is_linear() const noexcept override { return false; }  // advanced by Newmark, not exactly

  Eigen::Index dofs() const noexcept { return n_; }
  Eigen::Index floors() const noexcept { return nf_; }
  const ActuatedFrameModel& model() const noexcept { return m_; }
  const HydraulicActuatorParameters& actuator() const noexcept { return act_; }
  int substeps() const noexcept { return opt_.substeps; }
  /// Numeric factorisations so far (one per distinct substep length used).
  int factorisations() const noexcept { return factorisations_; }

  /// Frame state (relative to the ground).
  const Vector& displacement() const noexcept { return d_; }
  const Vector& velocity() const noexcept { return v_; }
  const Vector& acceleration() const noexcept { return a_; }
  /// S d: floor displacements relative to the ground [m].
  Vector floor_displacement() const { return m_.floor_selector * d_; }
  /// Z1 S d: inter-storey drifts [m].
  Vector drift() const { return Z1S_ * d_; }
  /// f_a: force of one actuator per storey [N].
  const Vector& actuator_force() const noexcept { return fa_; }
  /// max |f_a| over every substep end since construction / the last reset.
  double peak_actuator_force() const noexcept { return peak_fa_; }
  /// Absolute floor accelerations S a + x_g'' for a given ground acceleration.
  Vector floor_absolute_acceleration(double xg_ddot) const {
    return (m_.floor_selector * a_).array() + xg_ddot;
  }

  void prepare(double h) override {
    require_positive("h", h);
    set_tau(h / double(opt_.substeps));
  }

 protected:
  double do_advance(double, double h, const ConstRef& u, const ConstRef& z0, const ConstRef& z1,
                    Eigen::Ref<Vector> x) override {
    if (!u.allFinite()) throw InvalidArgument("u", "must be finite");
    if (!z0.allFinite() || !z1.allFinite()) throw InvalidArgument("z", "must be finite");
    const double tau = h / double(opt_.substeps);
    if (tau != tau_) set_tau(tau);
    const Matrix& Q = this->cost_Q();
    double cost = 0.0;
    Qx_.noalias() = Q * xr_;
    double q0 = xr_.dot(Qx_);
    const double c4 = 4.0 / tau, c2 = 2.0 / tau, c44 = 4.0 / (tau * tau);
    for (int s = 0; s < opt_.substeps; ++s) {
      const double w = double(s + 1) / double(opt_.substeps);
      const double xg1 = (1.0 - w) * z0(0) + w * z1(0);
      // actuator part known at t_n
      cfa_ = E_ * fa_;
      cfa_.noalias() += (act_.a1 * phi1_) * u;
      cfa_.noalias() -= (act_.a1 * phi1_) * delta_;
      // Newmark right-hand side
      tmp_ = c4 * v_ + a_;
      rhs_.noalias() = m_.M * tmp_;
      rhs_.noalias() += m_.C * v_;
      rhs_.noalias() -= m_.K * d_;
      rhs_.noalias() += xg1 * m_.ground_load;
      rhs_.noalias() += m_.actuator_matrix * cfa_;
      chol_.solve_into(rhs_, D_);
      a_ = c44 * D_ - c4 * v_ - a_;
      v_ = c2 * D_ - v_;
      d_ += D_;
      delta_new_.noalias() = Z1S_ * d_;
      fa_ = cfa_;
      fa_.noalias() -= gamma_ * (delta_new_ - delta_);
      delta_ = delta_new_;
      peak_fa_ = std::max(peak_fa_, fa_.cwiseAbs().maxCoeff());
      // reduced state and its cost (trapezoid)
      x_end_.head(nf_).noalias() = m_.floor_selector * d_;
      x_end_.segment(nf_, nf_).noalias() = m_.floor_selector * v_;
      x_end_.tail(nf_) = fa_ / opt_.force_unit;
      Qx_.noalias() = Q * x_end_;
      const double q1 = x_end_.dot(Qx_);
      cost += 0.5 * tau * (q0 + q1);
      q0 = q1;
    }
    xr_ = x_end_;
    x = xr_;
    return std::max(0.0, cost);
  }

  void do_output(double, const ConstRef&, const ConstRef&, const ConstRef& z, Eigen::Ref<Vector> y) const override {
    y.noalias() = m_.floor_selector * a_;
    y.array() += z(0);
  }

  void on_discontinuity() override {
    const Vector& x = this->state();
    if (x.size() != xr_.size()) return;  // during construction
    if (x == xr_) return;                 // an event without a state change
    peak_fa_ = 0.0;
    if (x.cwiseAbs().maxCoeff() == 0.0) {
      d_.setZero(), v_.setZero(), a_.setZero(), fa_.setZero(), delta_.setZero();
      xr_.setZero();
      return;
    }
    lift(x);
  }

 private:
  static Eigen::Index checked_floors(const ActuatedFrameModel& m) {
    if (m.floor_selector.rows() < 1) throw DimensionError("model.floor_selector", "must have at least one row");
    return m.floor_selector.rows();
  }

  void set_tau(double tau) {
    E_ = std::exp(-act_.a3 * tau);
    phi1_ = -std::expm1(-act_.a3 * tau) / act_.a3;
    phi2_ = tau / act_.a3 - phi1_ / act_.a3;
    gamma_ = (act_.a1 * phi2_ + act_.a2 * phi1_) / tau;
    SparseMatrix Keff = m_.K + (2.0 / tau) * m_.C + (4.0 / (tau * tau)) * m_.M + gamma_ * G_;
    Keff.makeCompressed();
    chol_.factor(Keff, "the coupled effective stiffness K + (2/tau) C + (4/tau^2) M + gamma B_a Z1 S");
    chol_.solve_into(rhs_, D_);  // CHOLMOD allocates its solve workspace here, once
    D_.setZero();
    tau_ = tau;
    ++factorisations_;
  }

  void lift(const Vector& x) {
    structures::SparseCholesky kc;
    kc.factor(m_.K, "K (state lift)");
    const SparseMatrix St = m_.floor_selector.transpose();
    Matrix KiSt(n_, nf_);
    Vector col(n_), sol(n_);
    for (Eigen::Index j = 0; j < nf_; ++j) {
      col = St.col(j);
      kc.solve_into(col, sol);
      KiSt.col(j) = sol;
    }
    const Matrix F = m_.floor_selector * KiSt;  // floor flexibility (SPD)
    Eigen::LDLT<Matrix> Fl(F);
    d_ = KiSt * Fl.solve(x.head(nf_));
    v_ = KiSt * Fl.solve(x.segment(nf_, nf_));
    fa_ = opt_.force_unit * x.tail(nf_);
    delta_ = Z1S_ * d_;
    Vector r = m_.actuator_matrix * fa_ - m_.C * v_ - m_.K * d_;
    structures::SparseCholesky mc;
    mc.factor(m_.M, "M (state lift: initial acceleration)");
    mc.solve_into(r, a_);
    xr_ = x;
  }

  ActuatedFrameModel m_;
  HydraulicActuatorParameters act_;
  ActuatedFramePlantOptions opt_;
  Eigen::Index n_ = 0, nf_ = 0;
  SparseMatrix Z1S_, G_;
  structures::SparseCholesky chol_;
  double tau_ = 0.0, E_ = 0.0, phi1_ = 0.0, phi2_ = 0.0, gamma_ = 0.0;
  int factorisations_ = 0;
  double peak_fa_ = 0.0;
  Vector d_, v_, a_, rhs_, tmp_, D_, fa_, delta_, delta_new_, cfa_, xr_, x_end_, Qx_;
};

/// The RM's matrices and maps (Rayleigh damping with the given coefficients;
/// thesis-notes item 15: RayleighCoefficients<double>::thesis() reproduces
/// the thesis). B_a is scaled to actuator.per_storey actuators per storey
/// (the frame's maps have one per column line, six).
/// @throws InvalidArgument (coefficients, an empty frame).
inline ActuatedFrameModel building20_rm_model(const structures::Benchmark20Frame& rm,
                                              const structures::RayleighCoefficients<double>& damping,
                                              const HydraulicActuatorParameters& actuator = {}) {
  actuator.validate();
  if (rm.n_floors() < 1 || rm.level_joints.empty()) throw InvalidArgument("rm", "has no floors");
  ActuatedFrameModel m;
  m.K = rm.frame.stiffness();
  m.M = rm.frame.mass();
  m.C = rm.frame.rayleigh_damping(damping);
  m.floor_selector = rm.floor_selector;
  const double lines = double(rm.level_joints[std::size_t(rm.floor_levels.front())].size());
  m.actuator_matrix = (double(actuator.per_storey) / lines) * rm.actuator_matrix;
  m.ground_load = rm.ground_load;
  return m;
}

/// The RM as an engine plant (see the header comment).
inline ActuatedFramePlant make_building20_rm_plant(const structures::Benchmark20Frame& rm,
                                                   const structures::RayleighCoefficients<double>& damping,
                                                   const HydraulicActuatorParameters& actuator = {},
                                                   const ActuatedFramePlantOptions& options = {}) {
  return ActuatedFramePlant(building20_rm_model(rm, damping, actuator), actuator, options);
}

/// The RM's k lowest natural frequencies [Hz] (structures::lowest_modes).
/// @throws as lowest_modes.
inline Eigen::VectorXd rm_natural_frequencies(const structures::Benchmark20Frame& rm, int k = 10) {
  return structures::lowest_modes(rm.frame.stiffness(), rm.frame.mass(), k).frequencies_hz;
}

/// The "actual masses of the levels of the RM model" (Remark 5.1) for the base
/// shear J4/J8: floor i's share of the horizontal rigid-body inertia,
///     m_i = sum over free ux DOFs e of h_i(y_e) (M_full r)_e,
/// with h_i the piecewise-linear hat function of the elevations (1 at floor
/// i, 0 at the floors above and below; the roof's is 1 above the floor
/// below). The hats form a partition of unity above the first floor, so the
/// m_i add up to the frame's horizontal mass above L1 minus the half storey
/// of columns below L2 that belongs to L1. @throws InvalidArgument.
inline Eigen::VectorXd rm_floor_masses(const structures::Benchmark20Frame& rm) {
  const Eigen::Index nf = rm.n_floors();
  if (nf < 1) throw InvalidArgument("rm", "has no floors");
  std::vector<double> e;  // elevations: ground level, then the floors
  e.push_back(rm.level_elevations[std::size_t(rm.ground_level)]);
  for (int l : rm.floor_levels) e.push_back(rm.level_elevations[std::size_t(l)]);
  const Eigen::VectorXd mr = -rm.ground_load;  // (M_full r)_free
  Eigen::VectorXd m = Eigen::VectorXd::Zero(nf);
  const auto& fr = rm.frame;
  for (Eigen::Index eq = 0; eq < mr.size(); ++eq) {
    if (fr.equation_dof(eq) != structures::Dof::Ux) continue;
    const double y = fr.node(fr.equation_node(eq)).y;
    for (Eigen::Index i = 0; i < nf; ++i) {
      const double lo = e[std::size_t(i)], mid = e[std::size_t(i + 1)];
      double hat = 0.0;
      if (y > lo && y <= mid) hat = (y - lo) / (mid - lo);
      if (y > mid) {
        if (i + 1 == nf) hat = 1.0;
        else {
          const double hi = e[std::size_t(i + 2)];
          if (y < hi) hat = (hi - y) / (hi - mid);
        }
      }
      m(i) += hat * mr(eq);
    }
  }
  return m;
}

}  // namespace plants
}  // namespace adastab
