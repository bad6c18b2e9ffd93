#pragma once
// adastab/plants/beam_moving_load_impl.hpp -- the template bodies of beam_moving_load.hpp (Eqs. (5.59)-(5.94)).

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/identify/parametric.hpp"
#include "adastab/plants/beam_moving_load.hpp"

namespace adastab {
namespace plants {

template <typename Scalar>
std::vector<Scalar> support_fractions(SupportLayout layout) {
  switch (layout) {
    case SupportLayout::equidistant: return {Scalar(0.2), Scalar(0.4), Scalar(0.6), Scalar(0.8)};
    case SupportLayout::table_literal: return {Scalar(0.205), Scalar(0.205), Scalar(0.205), Scalar(0.205)};
    case SupportLayout::staggered: break;
  }
  return {Scalar(0.205), Scalar(0.41), Scalar(0.615), Scalar(0.82)};
}

// ---------------------------------------------------------------------------
// BeamParameters
// ---------------------------------------------------------------------------

template <typename Scalar>
Scalar BeamParameters<Scalar>::support_stiffness() const {
  return support_stiffness_ratio * Scalar(48) * EI / (L * L * L);
}

template <typename Scalar>
Scalar BeamParameters<Scalar>::critical_speed() const {
  using std::sqrt;
  return Scalar(EIGEN_PI) / L * sqrt(EI / mu);
}

template <typename Scalar>
void BeamParameters<Scalar>::validate() const {
  using std::isfinite;
  auto pos = [](const char* name, Scalar v) {
    if (!(isfinite(static_cast<double>(v)) && v > Scalar(0))) throw InvalidArgument(name, "must be finite and > 0");
  };
  auto nonneg = [](const char* name, Scalar v) {
    if (!(isfinite(static_cast<double>(v)) && v >= Scalar(0))) throw InvalidArgument(name, "must be finite and >= 0");
  };
  pos("BeamParameters::mu", mu);
  pos("BeamParameters::EI", EI);
  pos("BeamParameters::L", L);
  if (!isfinite(static_cast<double>(P))) throw InvalidArgument("BeamParameters::P", "must be finite");
  nonneg("BeamParameters::support_stiffness_ratio", support_stiffness_ratio);
  nonneg("BeamParameters::c_min", c_min);
  if (!(isfinite(static_cast<double>(c_max)) && c_max > c_min))
    throw InvalidArgument("BeamParameters::c_max", "must be finite and > c_min");
  nonneg("BeamParameters::structural_damping_ratio", structural_damping_ratio);
  if (modes < 1) throw InvalidArgument("BeamParameters::modes", "must be >= 1");
  if (support_fractions.empty())
    throw InvalidArgument("BeamParameters::support_fractions", "must hold at least one support");
  for (Scalar f : support_fractions)
    if (!(isfinite(static_cast<double>(f)) && f > Scalar(0) && f < Scalar(1)))
      throw InvalidArgument("BeamParameters::support_fractions", "must lie in (0, 1) (a_j strictly inside the span)");
}

// ---------------------------------------------------------------------------
// BeamMovingLoad
// ---------------------------------------------------------------------------

template <typename Scalar>
BeamMovingLoad<Scalar>::BeamMovingLoad(const BeamParameters<Scalar>& params) : p_(params) {
  p_.validate();
  n_ = p_.modes;
  m_ = static_cast<Eigen::Index>(p_.support_fractions.size());
  const Scalar pi = Scalar(EIGEN_PI);
  Phi_.resize(n_, m_);
  for (Eigen::Index j = 0; j < m_; ++j)
    for (Eigen::Index l = 1; l <= n_; ++l)
      Phi_(l - 1, j) = std::sin(Scalar(l) * pi * p_.support_fractions[static_cast<std::size_t>(j)]);
  omega_.resize(n_);
  using std::sqrt;
  for (Eigen::Index l = 1; l <= n_; ++l) {
    const Scalar kl = Scalar(l) * pi / p_.L;
    omega_(l - 1) = kl * kl * sqrt(p_.EI / p_.mu);
  }
}

template <typename Scalar>
Scalar BeamMovingLoad<Scalar>::support_position(Eigen::Index j) const {
  check_support(j);
  return p_.support_fractions[static_cast<std::size_t>(j)] * p_.L;
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::mode_shapes(Scalar xi) const -> Vector {
  check_position("xi", xi);
  Vector phi(n_);
  const Scalar pi = Scalar(EIGEN_PI);
  for (Eigen::Index l = 1; l <= n_; ++l) phi(l - 1) = std::sin(Scalar(l) * pi * xi / p_.L);
  return phi;
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::G(Eigen::Index j) const -> Matrix {
  check_support(j);
  return Phi_.col(j) * Phi_.col(j).transpose();
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::mass_matrix() const -> Matrix {
  return p_.mu * Matrix::Identity(n_, n_);
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::stiffness_matrix() const -> Matrix {
  Matrix K = (Scalar(2) * p_.support_stiffness() / p_.L) * (Phi_ * Phi_.transpose());
  K.diagonal() += p_.mu * omega_.cwiseProduct(omega_);
  return K;
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::damping_matrix(const Vector& c) const -> Matrix {
  require_size("c", c, m_, 1);
  require_finite("c", c);
  Matrix C = (Scalar(2) / p_.L) * (Phi_ * c.asDiagonal() * Phi_.transpose());
  C.diagonal() += Scalar(2) * p_.structural_damping_ratio * p_.mu * omega_;
  return C;
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::damper_coefficients(const Vector& u) const -> Vector {
  require_size("u", u, m_, 1);
  require_finite("u", u);
  const Scalar half = (p_.c_max - p_.c_min) / Scalar(2), mid = (p_.c_max + p_.c_min) / Scalar(2);
  return (Vector::Constant(m_, mid) + half * u).eval();
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::A(BeamControlUnits units) const -> Matrix {
  const Vector c = units == BeamControlUnits::normalised
                       ? Vector::Constant(m_, (p_.c_max + p_.c_min) / Scalar(2))
                       : Vector::Zero(m_);
  return first_order(stiffness_matrix(), damping_matrix(c));
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::B(BeamControlUnits units) const -> std::vector<Matrix> {
  const Scalar f = units == BeamControlUnits::normalised ? (p_.c_max - p_.c_min) / (p_.L * p_.mu)
                                                         : Scalar(2) / (p_.L * p_.mu);
  std::vector<Matrix> Bs;
  Bs.reserve(static_cast<std::size_t>(m_));
  for (Eigen::Index j = 0; j < m_; ++j) {
    Matrix Bj = Matrix::Zero(2 * n_, 2 * n_);
    Bj.bottomRightCorner(n_, n_) = -f * (Phi_.col(j) * Phi_.col(j).transpose());
    Bs.push_back(std::move(Bj));
  }
  return Bs;
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::u_min(BeamControlUnits units) const -> Vector {
  return Vector::Constant(m_, units == BeamControlUnits::normalised ? Scalar(-1) : p_.c_min);
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::u_max(BeamControlUnits units) const -> Vector {
  return Vector::Constant(m_, units == BeamControlUnits::normalised ? Scalar(1) : p_.c_max);
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::state_matrix(const Vector& u) const -> Matrix {
  return first_order(stiffness_matrix(), damping_matrix(damper_coefficients(u)));
}

template <typename Scalar>
Scalar BeamMovingLoad<Scalar>::spectral_abscissa(const Vector& u) const {
  Eigen::EigenSolver<Matrix> es(state_matrix(u), false);
  return es.eigenvalues().real().maxCoeff();
}

template <typename Scalar>
std::vector<Eigen::Index> BeamMovingLoad<Scalar>::modes_at_support_nodes(Scalar tol) const {
  std::vector<Eigen::Index> r;
  for (Eigen::Index l = 0; l < n_; ++l)
    if (Phi_.row(l).cwiseAbs().maxCoeff() <= tol) r.push_back(l + 1);
  return r;
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::Q() const -> Matrix {
  Matrix Qm = Matrix::Zero(2 * n_, 2 * n_);
  Qm.topLeftCorner(n_, n_).setIdentity();
  return (Scalar(2) / p_.L) * Qm;
}

template <typename Scalar>
Scalar BeamMovingLoad<Scalar>::running_cost(const Vector& x) const {
  check_state(x);
  return Scalar(2) / p_.L * x.head(n_).squaredNorm();
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::load_input(Scalar s) const -> Vector {
  check_position("s", s);
  Vector b = Vector::Zero(2 * n_);
  if (!(s >= Scalar(0) && s < p_.L)) return b;
  b.tail(n_) = -mode_shapes(s) / p_.mu;
  return b;
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::load_forcing(Scalar s) const -> Vector {
  return p_.P * load_input(s);
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::disturbance_model(LoadOutput output) const -> std::shared_ptr<const LoadModel> {
  return std::make_shared<const LoadModel>(n_, p_.L, p_.mu, p_.P, output);
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::disturbance_input(LoadOutput output) const -> Matrix {
  if (output == LoadOutput::full) return Matrix::Identity(2 * n_, 2 * n_);
  Matrix Bz = Matrix::Zero(2 * n_, n_);
  Bz.bottomRows(n_).setIdentity();
  return Bz;
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::disturbance_parameters(Scalar s, Scalar v) -> Vector {
  Vector g(2);
  g << s, v;
  return g;
}

template <typename Scalar>
BilinearPlant<Scalar> BeamMovingLoad<Scalar>::bilinear_plant(BeamControlUnits units, LoadOutput output) const {
  BilinearPlant<Scalar> bp;
  bp.A = A(units);
  bp.B = B(units);
  bp.B_z = disturbance_input(output);
  bp.u_min = u_min(units);
  bp.u_max = u_max(units);
  bp.Q = Q();
  return bp;
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::derivative(const Vector& x, const Vector& u, Scalar s) const -> Vector {
  check_state(x);
  return state_matrix(u) * x + load_forcing(s);
}

template <typename Scalar>
Scalar BeamMovingLoad<Scalar>::deflection(const Vector& x, Scalar xi) const {
  check_state(x);
  return Scalar(2) / p_.L * mode_shapes(xi).dot(x.head(n_));
}

template <typename Scalar>
Scalar BeamMovingLoad<Scalar>::deflection_velocity(const Vector& x, Scalar xi) const {
  check_state(x);
  return Scalar(2) / p_.L * mode_shapes(xi).dot(x.tail(n_));
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::support_forces(const Vector& x, const Vector& u) const -> Vector {
  check_state(x);
  const Vector c = damper_coefficients(u);
  Vector f(m_);
  const Scalar k = p_.support_stiffness();
  for (Eigen::Index j = 0; j < m_; ++j) {
    const Scalar w = Scalar(2) / p_.L * Phi_.col(j).dot(x.head(n_));
    const Scalar wt = Scalar(2) / p_.L * Phi_.col(j).dot(x.tail(n_));
    f(j) = -(k * w + c(j) * wt);
  }
  return f;
}

template <typename Scalar>
auto BeamMovingLoad<Scalar>::first_order(const Matrix& K, const Matrix& C) const -> Matrix {
  Matrix Am = Matrix::Zero(2 * n_, 2 * n_);
  Am.topRightCorner(n_, n_).setIdentity();
  Am.bottomLeftCorner(n_, n_) = -K / p_.mu;
  Am.bottomRightCorner(n_, n_) = -C / p_.mu;
  return Am;
}

template <typename Scalar>
void BeamMovingLoad<Scalar>::check_support(Eigen::Index j) const {
  if (j < 0 || j >= m_) throw InvalidArgument("j", "must be a support index in [0, " + std::to_string(m_) + ")");
}

template <typename Scalar>
void BeamMovingLoad<Scalar>::check_position(const char* name, Scalar s) {
  if (!std::isfinite(static_cast<double>(s))) throw InvalidArgument(name, "must be finite");
}

template <typename Scalar>
void BeamMovingLoad<Scalar>::check_state(const Vector& x) const {
  require_size("x", x, 2 * n_, 1);
  require_finite("x", x);
}

// ---------------------------------------------------------------------------
// LoadMotion
// ---------------------------------------------------------------------------

template <typename Scalar>
LoadMotion<Scalar>::LoadMotion(std::string name, std::vector<Segment> segments, Scalar L, Scalar horizon)
    : name_(std::move(name)), seg_(std::move(segments)), L_(L), horizon_(horizon) {
  validate();
  leave_ = std::numeric_limits<Scalar>::infinity();
  for (std::size_t i = 0; i < seg_.size(); ++i) {
    const Scalar t_end = i + 1 < seg_.size() ? seg_[i + 1].t0 : std::numeric_limits<Scalar>::infinity();
    const Scalar tau = time_to_reach(seg_[i], L_);
    if (seg_[i].t0 + tau <= t_end) {
      leave_ = seg_[i].t0 + tau;
      break;
    }
  }
}

template <typename Scalar>
auto LoadMotion<Scalar>::thesis(BeamScenario scenario, Scalar L) -> LoadMotion {
  require_positive("L", L);
  const Scalar v0 = Scalar(12);                 // Eqs. (5.93)-(5.94): 12 t - 3/5 t^2
  const Scalar dec = v0 * v0 / L;               // 3/5 * 2 = 1.2 m/s^2 for L = 120
  const Scalar t_stop = L / v0;                 // 10 s for L = 120
  switch (scenario) {
    case BeamScenario::accelerating: {          // Eq. (5.91): min(L, 5/6 t^2)
      const Scalar a = Scalar(5) / Scalar(3);
      using std::sqrt;
      return LoadMotion(to_string(scenario), {{Scalar(0), Scalar(0), Scalar(0), a}}, L, sqrt(Scalar(2) * L / a));
    }
    case BeamScenario::constant_speed:          // Eq. (5.92): min(L, 13 t)
      return LoadMotion(to_string(scenario), {{Scalar(0), Scalar(0), Scalar(13), Scalar(0)}}, L, L / Scalar(13));
    case BeamScenario::decelerating_stop:       // Eq. (5.93)
      return LoadMotion(to_string(scenario),
                        {{Scalar(0), Scalar(0), v0, -dec}, {t_stop, L / Scalar(2), Scalar(0), Scalar(0)}}, L,
                        Scalar(25));
    case BeamScenario::stop_and_go:             // Eq. (5.94)
      return LoadMotion(to_string(scenario),
                        {{Scalar(0), Scalar(0), v0, -dec},
                         {t_stop, L / Scalar(2), Scalar(0), Scalar(0)},
                         {t_stop + Scalar(1), L / Scalar(2), Scalar(0), dec}},
                        L, Scalar(30));
  }
  throw InvalidArgument("scenario", "unknown beam scenario");
}

template <typename Scalar>
std::vector<Scalar> LoadMotion<Scalar>::breakpoints() const {
  std::vector<Scalar> b;
  for (std::size_t i = 1; i < seg_.size(); ++i)
    if (seg_[i].t0 < leave_ && seg_[i].t0 <= horizon_) b.push_back(seg_[i].t0);
  if (leave_ <= horizon_) b.push_back(leave_);
  return b;
}

template <typename Scalar>
auto LoadMotion<Scalar>::state(Scalar t) const -> State {
  if (!(std::isfinite(static_cast<double>(t)) && t >= Scalar(0)))
    throw InvalidArgument("t", "must be finite and >= 0");
  if (t >= leave_) return State{L_, Scalar(0), Scalar(0), false};
  const Segment& s = segment_at(t);
  const Scalar tau = t - s.t0;
  State st;
  st.position = std::min(L_, s.s0 + s.v0 * tau + s.a * tau * tau / Scalar(2));
  st.speed = s.v0 + s.a * tau;
  st.acceleration = s.a;
  st.on_beam = st.position >= Scalar(0) && st.position < L_;
  return st;
}

template <typename Scalar>
Scalar LoadMotion<Scalar>::max_speed() const {
  Scalar vmax = Scalar(0);
  for (std::size_t i = 0; i < seg_.size(); ++i) {
    if (seg_[i].t0 > horizon_ || seg_[i].t0 >= leave_) break;
    Scalar t_end = i + 1 < seg_.size() ? seg_[i + 1].t0 : horizon_;
    t_end = std::min({t_end, horizon_, leave_});
    vmax = std::max({vmax, seg_[i].v0, seg_[i].v0 + seg_[i].a * (t_end - seg_[i].t0)});
  }
  return vmax;
}

template <typename Scalar>
Scalar LoadMotion<Scalar>::time_to_reach(const Segment& s, Scalar target) {
  using std::sqrt;
  const Scalar d = target - s.s0;
  if (d <= Scalar(0)) return Scalar(0);
  if (s.a == Scalar(0)) return s.v0 > Scalar(0) ? d / s.v0 : std::numeric_limits<Scalar>::infinity();
  const Scalar disc = s.v0 * s.v0 + Scalar(2) * s.a * d;
  if (disc < Scalar(0)) return std::numeric_limits<Scalar>::infinity();
  // Stable root of a/2 tau^2 + v0 tau - d = 0: tau = 2d / (v0 + sqrt(disc)).
  const Scalar den = s.v0 + sqrt(disc);
  if (!(den > Scalar(0))) return std::numeric_limits<Scalar>::infinity();
  return Scalar(2) * d / den;
}

template <typename Scalar>
auto LoadMotion<Scalar>::segment_at(Scalar t) const -> const Segment& {
  std::size_t i = 0;
  while (i + 1 < seg_.size() && seg_[i + 1].t0 <= t) ++i;
  return seg_[i];
}

template <typename Scalar>
void LoadMotion<Scalar>::validate() const {
  using std::abs;
  auto finite = [](Scalar v) { return std::isfinite(static_cast<double>(v)); };
  if (!(finite(L_) && L_ > Scalar(0))) throw InvalidArgument("L", "must be finite and > 0");
  if (!(finite(horizon_) && horizon_ > Scalar(0))) throw InvalidArgument("horizon", "must be finite and > 0");
  if (seg_.empty()) throw InvalidArgument("segments", "must not be empty");
  for (const Segment& s : seg_)
    if (!(finite(s.t0) && finite(s.s0) && finite(s.v0) && finite(s.a)))
      throw InvalidArgument("segments", "must have finite t0, s0, v0, a");
  if (seg_[0].t0 != Scalar(0)) throw InvalidArgument("segments", "the first segment must start at t0 = 0");
  if (seg_[0].s0 < Scalar(0)) throw InvalidArgument("segments", "the load must start at s0 >= 0");
  const Scalar tol = Scalar(1e3) * std::numeric_limits<Scalar>::epsilon();
  for (std::size_t i = 0; i < seg_.size(); ++i) {
    const Segment& s = seg_[i];
    if (s.v0 < Scalar(0)) throw InvalidArgument("segments", "speed must be >= 0 (the load moves forward)");
    if (i + 1 < seg_.size()) {
      const Scalar dt = seg_[i + 1].t0 - s.t0;
      if (!(dt > Scalar(0))) throw InvalidArgument("segments", "start times must be strictly increasing");
      const Scalar v_end = s.v0 + s.a * dt;
      if (v_end < -tol * (abs(s.v0) + abs(s.a) * dt))
        throw InvalidArgument("segments", "speed must be >= 0 (the load moves forward)");
      // Once the load has left, later segments do not matter.
      const Scalar tau_leave = time_to_reach(s, L_);
      if (tau_leave <= dt) break;
      const Scalar s_end = s.s0 + s.v0 * dt + s.a * dt * dt / Scalar(2);
      if (abs(s_end - seg_[i + 1].s0) > tol * std::max(L_, abs(s_end)))
        throw InvalidArgument("segments", "position must be continuous between segments");
    } else if (s.a < Scalar(0)) {
      throw InvalidArgument("segments", "the last segment needs a >= 0 (speed must stay >= 0)");
    }
  }
}

}  // namespace plants
}  // namespace adastab
