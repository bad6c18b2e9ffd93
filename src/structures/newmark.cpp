// Newmark average-acceleration stepping of a sparse model
// (adastab/structures/newmark.hpp). Component adastab::sparse (K_eff is
// factorised by CHOLMOD through SparseCholesky).
#include "adastab/structures/newmark.hpp"

namespace adastab {
namespace structures {

NewmarkAverageAcceleration::NewmarkAverageAcceleration(const SparseMatrix& M, const SparseMatrix& C,
                                                       const SparseMatrix& K, double h)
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

void NewmarkAverageAcceleration::set_output_selector(const SparseMatrix& S) {
  if (S.cols() != n_) throw DimensionError("S", "must have size() columns");
  S_ = S;
  yd_ = Vector::Zero(S_.rows());
  yv_ = Vector::Zero(S_.rows());
  ya_ = Vector::Zero(S_.rows());
  update_outputs();
}

void NewmarkAverageAcceleration::set_state(const Eigen::Ref<const Vector>& d0, const Eigen::Ref<const Vector>& v0,
                                           const Eigen::Ref<const Vector>& a0, double t0) {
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

void NewmarkAverageAcceleration::set_state_from_load(const Eigen::Ref<const Vector>& d0,
                                                     const Eigen::Ref<const Vector>& v0,
                                                     const Eigen::Ref<const Vector>& f0, double t0) {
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

void NewmarkAverageAcceleration::reset() {
  d_.setZero();
  v_.setZero();
  a_.setZero();
  t_ = 0.0;
  steps_ = 0;
  update_outputs();
}

void NewmarkAverageAcceleration::step(const Eigen::Ref<const Vector>& f_next) {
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

void NewmarkAverageAcceleration::step(double h, const Eigen::Ref<const Vector>& f_next) {
  check_h(h);
  if (h != h_) set_h(h, false);
  step(f_next);
}

double NewmarkAverageAcceleration::energy() {
  tmp_.noalias() = M_ * v_;
  double e = v_.dot(tmp_);
  tmp_.noalias() = K_ * d_;
  e += d_.dot(tmp_);
  return 0.5 * e;
}

long long NewmarkAverageAcceleration::cholmod_malloc_count() { return chol_.cholmod_malloc_count(); }

void NewmarkAverageAcceleration::check_h(double h) {
  if (!(std::isfinite(h) && h > 0.0)) throw InvalidArgument("h", "must be finite and > 0");
}

void NewmarkAverageAcceleration::check_vec(const char* name, const Eigen::Ref<const Vector>& x) const {
  if (x.size() != n_) throw DimensionError(name, "must have size() entries");
  if (!x.allFinite()) throw InvalidArgument(name, "must have finite entries");
}

void NewmarkAverageAcceleration::set_h(double h, bool first) {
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

void NewmarkAverageAcceleration::update_outputs() {
  if (S_.rows() == 0) return;
  yd_.noalias() = S_ * d_;
  yv_.noalias() = S_ * v_;
  ya_.noalias() = S_ * a_;
}

}  // namespace structures
}  // namespace adastab
