// The finite-element reference model with its actuators as an engine plant
// (plants/building20_rm_plant.hpp): Newmark average acceleration with the
// actuators integrated exactly over each substep, one CHOLMOD factorisation
// per substep length (structures::SparseCholesky, held behind the plant's
// private Factorisation so that no installed header sees SuiteSparse).
#include "adastab/plants/building20_rm_plant.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/structures/modal.hpp"
#include "adastab/structures/sparse_cholesky.hpp"

namespace adastab {
namespace plants {

struct ActuatedFramePlant::Factorisation {
  structures::SparseCholesky chol;
};

ActuatedFramePlant::ActuatedFramePlant(ActuatedFrameModel model, const HydraulicActuatorParameters& actuator,
                                       const ActuatedFramePlantOptions& options)
    : Base(3 * checked_floors(model), model.floor_selector.rows(), 1, model.floor_selector.rows()),
      m_(std::move(model)),
      act_(actuator),
      opt_(options),
      chol_(std::make_unique<Factorisation>()) {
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

ActuatedFramePlant::~ActuatedFramePlant() = default;

const char* ActuatedFramePlant::name() const noexcept { return "building20 RM (FE frame + actuators)"; }
bool ActuatedFramePlant::is_linear() const noexcept { return false; }  // advanced by Newmark, not exactly

auto ActuatedFramePlant::floor_displacement() const -> Vector { return m_.floor_selector * d_; }
auto ActuatedFramePlant::drift() const -> Vector { return Z1S_ * d_; }
auto ActuatedFramePlant::floor_absolute_acceleration(double xg_ddot) const -> Vector {
  return (m_.floor_selector * a_).array() + xg_ddot;
}

void ActuatedFramePlant::prepare(double h) {
  require_positive("h", h);
  set_tau(h / double(opt_.substeps));
}

double ActuatedFramePlant::do_advance(double, double h, const ConstRef& u, const ConstRef& z0, const ConstRef& z1,
                                      Eigen::Ref<Vector> x) {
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
    chol_->chol.solve_into(rhs_, D_);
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

void ActuatedFramePlant::do_output(double, const ConstRef&, const ConstRef&, const ConstRef& z,
                                   Eigen::Ref<Vector> y) const {
  y.noalias() = m_.floor_selector * a_;
  y.array() += z(0);
}

void ActuatedFramePlant::on_discontinuity() {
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

Eigen::Index ActuatedFramePlant::checked_floors(const ActuatedFrameModel& m) {
  if (m.floor_selector.rows() < 1) throw DimensionError("model.floor_selector", "must have at least one row");
  return m.floor_selector.rows();
}

void ActuatedFramePlant::set_tau(double tau) {
  E_ = std::exp(-act_.a3 * tau);
  phi1_ = -std::expm1(-act_.a3 * tau) / act_.a3;
  phi2_ = tau / act_.a3 - phi1_ / act_.a3;
  gamma_ = (act_.a1 * phi2_ + act_.a2 * phi1_) / tau;
  SparseMatrix Keff = m_.K + (2.0 / tau) * m_.C + (4.0 / (tau * tau)) * m_.M + gamma_ * G_;
  Keff.makeCompressed();
  chol_->chol.factor(Keff, "the coupled effective stiffness K + (2/tau) C + (4/tau^2) M + gamma B_a Z1 S");
  chol_->chol.solve_into(rhs_, D_);  // CHOLMOD allocates its solve workspace here, once
  D_.setZero();
  tau_ = tau;
  ++factorisations_;
}

void ActuatedFramePlant::lift(const Vector& x) {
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

ActuatedFrameModel building20_rm_model(const structures::Benchmark20Frame& rm,
                                       const structures::RayleighCoefficients<double>& damping,
                                       const HydraulicActuatorParameters& actuator) {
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

ActuatedFramePlant make_building20_rm_plant(const structures::Benchmark20Frame& rm,
                                            const structures::RayleighCoefficients<double>& damping,
                                            const HydraulicActuatorParameters& actuator,
                                            const ActuatedFramePlantOptions& options) {
  return ActuatedFramePlant(building20_rm_model(rm, damping, actuator), actuator, options);
}

Eigen::VectorXd rm_natural_frequencies(const structures::Benchmark20Frame& rm, int k) {
  return structures::lowest_modes(rm.frame.stiffness(), rm.frame.mass(), k).frequencies_hz;
}

Eigen::VectorXd rm_floor_masses(const structures::Benchmark20Frame& rm) {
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
