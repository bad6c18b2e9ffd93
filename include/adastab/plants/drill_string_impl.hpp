#pragma once
// adastab/plants/drill_string_impl.hpp -- the template bodies of drill_string.hpp (Eqs. (5.1)-(5.32)).

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/plants/drill_string.hpp"

namespace adastab {
namespace plants {

namespace detail {

template <typename Scalar>
void require_positive_named(const std::string& name, Scalar v) {
  if (!(std::isfinite(static_cast<double>(v)) && v > Scalar(0)))
    throw InvalidArgument(name, "must be finite and > 0 (is " + std::to_string(static_cast<double>(v)) + ")");
}
template <typename Scalar>
void require_nonnegative_named(const std::string& name, Scalar v) {
  if (!(std::isfinite(static_cast<double>(v)) && v >= Scalar(0)))
    throw InvalidArgument(name, "must be finite and >= 0 (is " + std::to_string(static_cast<double>(v)) + ")");
}
template <typename Scalar>
void require_finite_named(const std::string& name, Scalar v) {
  if (!std::isfinite(static_cast<double>(v))) throw InvalidArgument(name, "must be finite");
}

// A time within this many seconds (relative to max(1,|t|)) of a switch or a
// noise sample instant counts as that instant, so that t = i*h computed in
// floating point lands on the right side of the jump.
template <typename Scalar>
Scalar time_tolerance(Scalar t) {
  return Scalar(1e-9) * std::max(Scalar(1), std::abs(t));
}

/// The counter-based generator of the friction noise (defined in the library).
std::uint64_t splitmix64(std::uint64_t x);

template <typename Scalar>
DsMatrix<Scalar> chain_matrix(const std::array<Scalar, 3>& v) {
  DsMatrix<Scalar> K = DsMatrix<Scalar>::Zero(4, 4);
  for (int i = 0; i < 3; ++i) {
    const Scalar s = v[static_cast<std::size_t>(i)];
    K(i, i) += s;
    K(i + 1, i + 1) += s;
    K(i, i + 1) -= s;
    K(i + 1, i) -= s;
  }
  return K;
}

}  // namespace detail

template <typename Scalar>
void DrillStringParameters<Scalar>::validate(const std::string& prefix) const {
  detail::require_positive_named(prefix + ".R_dc", R_dc);
  detail::require_positive_named(prefix + ".L", L);
  detail::require_positive_named(prefix + ".K_e", K_e);
  for (std::size_t i = 0; i < 4; ++i)
    detail::require_positive_named(prefix + ".I[" + std::to_string(i) + "]", I[i]);
  for (std::size_t i = 0; i < 3; ++i) {
    detail::require_positive_named(prefix + ".k[" + std::to_string(i) + "]", k[i]);
    detail::require_nonnegative_named(prefix + ".c[" + std::to_string(i) + "]", c[i]);
  }
  detail::require_finite_named(prefix + ".u_min", u_min);
  detail::require_finite_named(prefix + ".u_max", u_max);
  if (!(u_min < u_max)) throw InvalidArgument(prefix + ".u_min", "must be < u_max");
}

template <typename Scalar>
void FrictionParameters<Scalar>::validate(const std::string& prefix) const {
  detail::require_nonnegative_named(prefix + ".T_C", T_C);
  detail::require_nonnegative_named(prefix + ".T_B", T_B);
  detail::require_nonnegative_named(prefix + ".c_v", c_v);
  detail::require_nonnegative_named(prefix + ".f_T", f_T);
  detail::require_positive_named(prefix + ".omega_c", omega_c);
}

template <typename Scalar>
FrictionBranch friction_branch(const FrictionParameters<Scalar>& p, Scalar omega) {
  return std::abs(omega) < p.omega_c ? FrictionBranch::Stick : FrictionBranch::Slip;
}

template <typename Scalar>
Scalar friction_torque(const FrictionParameters<Scalar>& p, Scalar omega) {
  using std::abs;
  using std::exp;
  const Scalar a = abs(omega);
  if (a >= p.omega_c) {
    const Scalar s = omega > Scalar(0) ? Scalar(1) : Scalar(-1);
    return (p.T_C + (p.T_B - p.T_C) * exp(-p.c_v * a)) * s + p.f_T * omega;
  }
  return (omega / p.omega_c) * (p.T_C + (p.T_B - p.T_C) * exp(-p.c_v * p.omega_c) + p.f_T * p.omega_c);
}

template <typename Scalar>
Scalar friction_torque_slope(const FrictionParameters<Scalar>& p, Scalar omega) {
  using std::abs;
  using std::exp;
  const Scalar a = abs(omega);
  if (a >= p.omega_c) return -p.c_v * (p.T_B - p.T_C) * exp(-p.c_v * a) + p.f_T;
  return (p.T_C + (p.T_B - p.T_C) * exp(-p.c_v * p.omega_c) + p.f_T * p.omega_c) / p.omega_c;
}

template <typename Scalar>
FrictionParameters<Scalar> table_5_3_first_stage() {
  return {Scalar(200), Scalar(210), Scalar(0.05), Scalar(0.001), Scalar(1e-4)};
}
template <typename Scalar>
FrictionParameters<Scalar> table_5_3_second_stage() {
  return {Scalar(45), Scalar(310.5518), Scalar(0.05), Scalar(0.001), Scalar(1e-4)};
}
template <typename Scalar>
FrictionParameters<Scalar> table_5_4_T1() {
  return {Scalar(60), Scalar(200), Scalar(0.05), Scalar(0.001), Scalar(1e-4)};
}
template <typename Scalar>
FrictionParameters<Scalar> table_5_4_T2() {
  return {Scalar(100), Scalar(160), Scalar(0.05), Scalar(0.001), Scalar(1e-4)};
}
template <typename Scalar>
FrictionParameters<Scalar> single_friction_parameters() {
  return table_5_3_first_stage<Scalar>();
}

template <typename Scalar>
const FrictionParameters<Scalar>& FrictionChannel<Scalar>::params_at(Scalar t) const {
  std::size_t i = 0;
  while (i + 1 < schedule.size() && t >= schedule[i + 1].t_start - detail::time_tolerance(schedule[i + 1].t_start))
    ++i;
  return schedule[i].params;
}

template <typename Scalar>
Scalar FrictionChannel<Scalar>::noise_at(Scalar t) const {
  if (!(noise_variance > Scalar(0))) return Scalar(0);
  const double r = static_cast<double>(t) / static_cast<double>(noise_hold);
  double kf = std::floor(r);
  if (r - kf > 1.0 - 1e-9) kf += 1.0;  // t = k hold computed slightly low
  const auto k = static_cast<std::int64_t>(kf);
  const std::uint64_t bits =
      detail::splitmix64(noise_seed ^ detail::splitmix64(static_cast<std::uint64_t>(k)));
  const double u01 = static_cast<double>(bits >> 11) * (1.0 / 9007199254740992.0);  // [0,1)
  const double a = std::sqrt(3.0 * static_cast<double>(noise_variance));
  return static_cast<Scalar>(a * (2.0 * u01 - 1.0));
}

template <typename Scalar>
void FrictionChannel<Scalar>::validate(const std::string& prefix) const {
  if (body < 0 || body > 3) throw InvalidArgument(prefix + ".body", "must be in 0..3 (the bodies I0..I3)");
  if (schedule.empty()) throw InvalidArgument(prefix + ".schedule", "must not be empty");
  if (schedule.front().t_start != Scalar(0))
    throw InvalidArgument(prefix + ".schedule[0].t_start", "must be 0");
  for (std::size_t i = 0; i < schedule.size(); ++i) {
    const std::string pi = prefix + ".schedule[" + std::to_string(i) + "]";
    detail::require_finite_named(pi + ".t_start", schedule[i].t_start);
    if (i > 0 && !(schedule[i].t_start > schedule[i - 1].t_start))
      throw InvalidArgument(pi + ".t_start", "must be > the previous phase's t_start");
    schedule[i].params.validate(pi + ".params");
  }
  detail::require_nonnegative_named(prefix + ".noise_variance", noise_variance);
  if (noise_variance > Scalar(0)) detail::require_positive_named(prefix + ".noise_hold", noise_hold);
}

template <typename Scalar>
DsMatrix<Scalar> drill_string_mass_matrix(const DrillStringParameters<Scalar>& p) {
  DsMatrix<Scalar> M = DsMatrix<Scalar>::Zero(4, 4);
  for (int i = 0; i < 4; ++i) M(i, i) = p.I[static_cast<std::size_t>(i)];
  return M;
}

template <typename Scalar>
DsMatrix<Scalar> drill_string_stiffness_matrix(const DrillStringParameters<Scalar>& p) {
  return detail::chain_matrix(p.k);
}
template <typename Scalar>
DsMatrix<Scalar> drill_string_damping_matrix(const DrillStringParameters<Scalar>& p) {
  return detail::chain_matrix(p.c);
}

template <typename Scalar>
DsMatrix<Scalar> drill_string_A(const DrillStringParameters<Scalar>& p) {
  const DsMatrix<Scalar> M = drill_string_mass_matrix(p);
  const DsMatrix<Scalar> Minv = M.diagonal().cwiseInverse().asDiagonal();
  DsMatrix<Scalar> A = DsMatrix<Scalar>::Zero(9, 9);
  A.block(0, 4, 4, 4).setIdentity();
  A.block(4, 0, 4, 4) = -Minv * drill_string_stiffness_matrix(p);
  A.block(4, 4, 4, 4) = -Minv * drill_string_damping_matrix(p);
  A(4, 8) = Scalar(1) / p.I[0];  // M^-1 F_DC
  A(8, 4) = -p.K_e * p.K_e / p.L;
  A(8, 8) = -p.R_dc / p.L;
  return A;
}

template <typename Scalar>
DsVector<Scalar> drill_string_B(const DrillStringParameters<Scalar>& p) {
  DsVector<Scalar> B = DsVector<Scalar>::Zero(9);
  B(8) = p.K_e / p.L;
  return B;
}

template <typename Scalar>
DsMatrix<Scalar> drill_string_Bz(const DrillStringParameters<Scalar>& p, const std::vector<int>& bodies) {
  DsMatrix<Scalar> Bz = DsMatrix<Scalar>::Zero(9, static_cast<Eigen::Index>(bodies.size()));
  for (std::size_t j = 0; j < bodies.size(); ++j) {
    const int b = bodies[j];
    if (b < 0 || b > 3) throw InvalidArgument("bodies", "must be in 0..3");
    Bz(4 + b, static_cast<Eigen::Index>(j)) = -Scalar(1) / p.I[static_cast<std::size_t>(b)];
  }
  return Bz;
}

template <typename Scalar>
std::array<Scalar, 3> drill_string_static_twist(const DrillStringParameters<Scalar>& p,
                                                const std::vector<int>& bodies,
                                                const std::vector<Scalar>& torques) {
  if (bodies.size() != torques.size()) throw DimensionError("torques", "must have one entry per body");
  std::array<Scalar, 3> xi{{Scalar(0), Scalar(0), Scalar(0)}};
  Scalar acc = Scalar(0);
  for (int l = 1; l <= 3; ++l) {
    Scalar carried = Scalar(0);
    for (std::size_t j = 0; j < bodies.size(); ++j)
      if (bodies[j] >= l) carried += torques[j];
    acc -= carried / p.k[static_cast<std::size_t>(l - 1)];
    xi[static_cast<std::size_t>(l - 1)] = acc;
  }
  return xi;
}

template <typename Scalar>
std::vector<Scalar> DrillStringScenario<Scalar>::event_times() const {
  std::vector<Scalar> ev;
  for (const auto& ch : channels)
    for (std::size_t i = 1; i < ch.schedule.size(); ++i)
      if (ch.schedule[i].t_start < duration) ev.push_back(ch.schedule[i].t_start);
  std::sort(ev.begin(), ev.end());
  ev.erase(std::unique(ev.begin(), ev.end()), ev.end());
  return ev;
}

template <typename Scalar>
void DrillStringScenario<Scalar>::validate(const std::string& prefix) const {
  detail::require_positive_named(prefix + ".duration", duration);
  detail::require_finite_named(prefix + ".omega_d", omega_d);
  if (kind == DisturbanceKind::Friction) {
    if (channels.empty()) throw InvalidArgument(prefix + ".channels", "must not be empty for a friction scenario");
    for (std::size_t j = 0; j < channels.size(); ++j)
      channels[j].validate(prefix + ".channels[" + std::to_string(j) + "]");
  } else {
    detail::require_positive_named(prefix + ".frequency", frequency);
    detail::require_nonnegative_named(prefix + ".amplitude", amplitude);
    if (sinusoid_body < 0 || sinusoid_body > 3)
      throw InvalidArgument(prefix + ".sinusoid_body", "must be in 0..3");
  }
  if (x0.size() != 0) {
    const std::string n = prefix + ".x0";
    require_size(n.c_str(), x0, 9, 1);
    require_finite(n.c_str(), x0);
  }
}

template <typename Scalar>
DrillStringScenario<Scalar> drill_string_scenario(const std::string& name, std::uint64_t noise_seed) {
  DrillStringScenario<Scalar> s;
  s.name = name;
  s.omega_d = Scalar(10);
  s.x0 = DsVector<Scalar>::Zero(9);
  auto single = [&](Scalar variance) {
    FrictionChannel<Scalar> ch;
    ch.name = "T_F";
    ch.body = 3;
    ch.schedule = {{Scalar(0), single_friction_parameters<Scalar>()}};
    ch.noise_variance = variance;
    ch.noise_hold = Scalar(0.005);
    ch.noise_seed = noise_seed;
    return ch;
  };
  const std::string note12 =
      "Table 5.2 (friction of scenario 1) is missing from the thesis: the first stage of Table 5.3 is "
      "used (docs/interpretations.md#missing-table-5-2); compare the controllers by ratio as well as by value.";
  if (name == "single_friction") {
    s.description = "single friction characteristic at the bit, w_d = 10 rad/s, from rest";
    s.duration = Scalar(8);
    s.channels = {single(Scalar(0))};
    s.source = "Sec. 5.1 'The case with a single friction', Table 5.2 (missing), Figs. 5.2-5.4";
    s.notes = note12;
  } else if (name == "noise_1" || name == "noise_200") {
    const Scalar g = name == "noise_1" ? Scalar(1) : Scalar(200);
    s.description = "single friction plus uniform noise of variance " + std::string(name == "noise_1" ? "1" : "200") +
                    " N^2 m^2 on the friction torque";
    s.duration = Scalar(8);
    s.channels = {single(g)};
    s.source = "Sec. 5.1 'single friction characteristics with a noise', Figs. 5.5-5.8";
    s.notes = note12 +
              " The noise is zero-mean uniform with variance g, added to the friction torque (it acts on the bit and "
              "is measured with it), a new value every 5 ms (one sampling period), seed " +
              std::to_string(noise_seed) + ".";
  } else if (name == "switched_friction") {
    s.description = "friction of Table 5.3: first stage on [0, 1) s, second stage from t = 1 s";
    s.duration = Scalar(9);
    FrictionChannel<Scalar> ch;
    ch.name = "T_F";
    ch.body = 3;
    ch.schedule = {{Scalar(0), table_5_3_first_stage<Scalar>()}, {Scalar(1), table_5_3_second_stage<Scalar>()}};
    s.channels = {ch};
    s.source = "Sec. 5.1 'The case with varying friction characteristics', Table 5.3, Figs. 5.9-5.11";
    s.notes = "Both stages give the same T_F(w_d) (206.0753 N m, to 3e-6), so u_d and x_d do not jump.";
  } else if (name == "two_frictions") {
    s.description = "two frictions of Table 5.4: T1 on the bit (body 3), T2 on body 2";
    s.duration = Scalar(8);
    FrictionChannel<Scalar> t2;
    t2.name = "T2";
    t2.body = 2;
    t2.schedule = {{Scalar(0), table_5_4_T2<Scalar>()}};
    FrictionChannel<Scalar> t1;
    t1.name = "T1";
    t1.body = 3;
    t1.schedule = {{Scalar(0), table_5_4_T1<Scalar>()}};
    s.channels = {t2, t1};
    s.source = "Sec. 5.1 'The case with two friction characteristics', Eqs. (5.30)-(5.32), Table 5.4, Figs. 5.12-5.14";
    s.notes = "Simulation time not stated in the thesis: 8 s (as scenario 1). z = [T2, T1] in the order of "
              "Eq. (5.30); the printed first column of Eq. (5.31) is read as -1/I2 on phi2' (Eq. (5.32)).";
  } else {
    std::string valid;
    for (const auto& n : drill_string_scenario_names()) valid += (valid.empty() ? "" : ", ") + n;
    throw InvalidArgument("name", "is not a drill-string scenario (got '" + name + "'; valid: " + valid + ")");
  }
  return s;
}

template <typename Scalar>
void SpectralSweep<Scalar>::validate(const std::string& prefix) const {
  detail::require_positive_named(prefix + ".f_min", f_min);
  detail::require_positive_named(prefix + ".f_max", f_max);
  if (f_max < f_min) throw InvalidArgument(prefix + ".f_max", "must be >= f_min");
  if (points < 1) throw InvalidArgument(prefix + ".points", "must be >= 1");
  if (points == 1 && f_max != f_min) throw InvalidArgument(prefix + ".points", "must be >= 2 when f_max > f_min");
  detail::require_nonnegative_named(prefix + ".amplitude", amplitude);
  if (body < 0 || body > 3) throw InvalidArgument(prefix + ".body", "must be in 0..3");
  detail::require_nonnegative_named(prefix + ".settle_time_min", settle_time_min);
  if (settle_periods < 0) throw InvalidArgument(prefix + ".settle_periods", "must be >= 0");
  detail::require_nonnegative_named(prefix + ".measure_time_min", measure_time_min);
  if (measure_periods_min < 1) throw InvalidArgument(prefix + ".measure_periods_min", "must be >= 1");
}

template <typename Scalar>
std::vector<Scalar> SpectralSweep<Scalar>::frequencies() const {
  validate();
  std::vector<Scalar> f(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i) {
    const Scalar r = points == 1 ? Scalar(0) : Scalar(i) / Scalar(points - 1);
    f[static_cast<std::size_t>(i)] =
        log_spacing ? f_min * std::pow(f_max / f_min, r) : f_min + (f_max - f_min) * r;
  }
  f.back() = f_max;
  return f;
}

template <typename Scalar>
Scalar SpectralSweep<Scalar>::settle_time(Scalar f) const {
  return std::max(settle_time_min, Scalar(settle_periods) / f);
}

template <typename Scalar>
Scalar SpectralSweep<Scalar>::measure_time(Scalar f) const {
  const Scalar periods = std::max(Scalar(measure_periods_min), std::ceil(measure_time_min * f));
  return periods / f;
}

template <typename Scalar>
Scalar SpectralSweep<Scalar>::disturbance(Scalar f, Scalar t) const {
  return amplitude * std::sin(Scalar(2) * Scalar(3.14159265358979323846) * f * t);
}

template <typename Scalar>
DrillStringScenario<Scalar> spectral_sweep_scenario(const SpectralSweep<Scalar>& sweep, Scalar f) {
  sweep.validate();
  detail::require_positive_named("f", f);
  DrillStringScenario<Scalar> s;
  std::ostringstream n;
  n << "spectral_sweep_" << static_cast<double>(f) << "Hz";
  s.name = n.str();
  s.description = "sinusoidal torque at body " + std::to_string(sweep.body) + ", origin target";
  s.kind = DisturbanceKind::Sinusoid;
  s.omega_d = Scalar(0);
  s.frequency = f;
  s.amplitude = sweep.amplitude;
  s.sinusoid_body = sweep.body;
  s.duration = sweep.duration(f);
  s.x0 = DsVector<Scalar>::Zero(9);
  s.source = "Sec. 5.1 'Spectral analysis', Figs. 5.15-5.16";
  s.notes = "Amplitude and frequency grid not stated in the thesis (defaults: 1 N m, 30 log-spaced points); the "
            "plant is the linear model (5.4) steered to the origin; the figures show phi1, phi1', phi3, phi3'.";
  return s;
}

template <typename Scalar>
Scalar steady_state_amplitude(const Eigen::Ref<const DsVector<Scalar>>& t, const Eigen::Ref<const DsVector<Scalar>>& y,
                              Scalar f, Scalar t_from) {
  if (t.size() != y.size()) throw DimensionError("y", "must have as many samples as t");
  detail::require_positive_named("f", f);
  require_finite("t", t);
  require_finite("y", y);
  Eigen::Index m = 0;
  for (Eigen::Index i = 0; i < t.size(); ++i) m += t(i) >= t_from ? 1 : 0;
  if (m < 3) throw InvalidArgument("t", "must have at least 3 samples at or after t_from");
  DsMatrix<Scalar> H(m, 3);
  DsVector<Scalar> r(m);
  const Scalar w = Scalar(2) * Scalar(3.14159265358979323846) * f;
  Eigen::Index row = 0;
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    if (t(i) < t_from) continue;
    H(row, 0) = Scalar(1);
    H(row, 1) = std::sin(w * t(i));
    H(row, 2) = std::cos(w * t(i));
    r(row) = y(i);
    ++row;
  }
  const DsVector<Scalar> c = H.colPivHouseholderQr().solve(r);
  return std::sqrt(c(1) * c(1) + c(2) * c(2));
}

template <typename Scalar>
DrillStringDesign<Scalar> thesis_design(Eigen::Index disturbances) {
  if (disturbances < 1) throw InvalidArgument("disturbances", "must be >= 1");
  DrillStringDesign<Scalar> d;
  d.Q = DsMatrix<Scalar>::Zero(9, 9);
  d.Q.topLeftCorner(8, 8).setIdentity();
  d.R = DsMatrix<Scalar>::Constant(1, 1, Scalar(1e-4));
  d.V = Scalar(5.5) * DsMatrix<Scalar>::Identity(9, 9);
  d.W = DsMatrix<Scalar>::Identity(disturbances, disturbances);
  return d;
}

template <typename Scalar>
Scalar DrillStringMetricWeights<Scalar>::J_x_rate(const Eigen::Ref<const DsVector<Scalar>>& eps) const {
  return eps.dot(Q_x * eps);
}

template <typename Scalar>
Scalar DrillStringMetricWeights<Scalar>::E_u_rate(Scalar u_eps) const {
  const Scalar u = u_eps + u_offset;
  return u * u / R_dc;
}

template <typename Scalar>
DrillStringPlant<Scalar>::DrillStringPlant(const DrillStringParameters<Scalar>& params,
                                           const DrillStringScenario<Scalar>& scenario)
    : p_(params), s_(scenario) {
  p_.validate();
  s_.validate();
  std::vector<int> bodies;
  std::vector<Scalar> tref;
  if (s_.kind == DisturbanceKind::Friction) {
    for (const auto& ch : s_.channels) {
      bodies.push_back(ch.body);
      tref.push_back(friction_torque(ch.schedule.front().params, s_.omega_d));
    }
  } else {
    bodies.push_back(s_.sinusoid_body);
    tref.push_back(Scalar(0));
  }
  bodies_ = bodies;
  A_ = drill_string_A(p_);
  B_ = drill_string_B(p_);
  Bz_ = drill_string_Bz(p_, bodies);
  T_ref_ = Eigen::Map<const Vector>(tref.data(), static_cast<Eigen::Index>(tref.size()));
  xi_ = drill_string_static_twist(p_, bodies, tref);
  u_d_ = (p_.R_dc * T_ref_.sum() + p_.K_e * p_.K_e * s_.omega_d) / p_.K_e;
  if (!(u_d_ >= p_.u_min && u_d_ <= p_.u_max)) {
    std::ostringstream m;
    m << "gives an operating voltage u_d = " << static_cast<double>(u_d_) << " V outside [" << p_.u_min << ", "
      << p_.u_max << "] V";
    throw NotWellPosedError("scenario.omega_d", m.str());
  }
  x0_ = s_.x0.size() == 9 ? s_.x0 : Vector::Zero(9);
}

template <typename Scalar>
auto DrillStringPlant<Scalar>::C() const -> Matrix {
  return Matrix::Identity(9, 9);
}

template <typename Scalar>
auto DrillStringPlant<Scalar>::reference_state(Scalar t) const -> Vector {
  Vector xd(9);
  const Scalar th = s_.omega_d * t;
  xd << th, th + xi_[0], th + xi_[1], th + xi_[2], s_.omega_d, s_.omega_d, s_.omega_d, s_.omega_d, T_ref_.sum();
  return xd;
}

template <typename Scalar>
auto DrillStringPlant<Scalar>::reference_rate() const -> Vector {
  Vector r = Vector::Zero(9);
  r.head(4).setConstant(s_.omega_d);
  return r;
}

template <typename Scalar>
auto DrillStringPlant<Scalar>::to_error(Scalar t, const Eigen::Ref<const Vector>& x) const -> Vector {
  require_size("x", x, 9, 1);
  return x - reference_state(t);
}

template <typename Scalar>
auto DrillStringPlant<Scalar>::to_physical(Scalar t, const Eigen::Ref<const Vector>& eps) const -> Vector {
  require_size("eps", eps, 9, 1);
  return eps + reference_state(t);
}

template <typename Scalar>
auto DrillStringPlant<Scalar>::initial_error_state() const -> Vector {
  return x0_ - reference_state(Scalar(0));
}

template <typename Scalar>
Scalar DrillStringPlant<Scalar>::channel_speed(Eigen::Index j, const Eigen::Ref<const Vector>& eps) const {
  return s_.omega_d + eps(4 + bodies_[static_cast<std::size_t>(j)]);
}

template <typename Scalar>
void DrillStringPlant<Scalar>::disturbance(Scalar t, const Eigen::Ref<const Vector>& eps, Eigen::Ref<Vector> z) const {
  for (Eigen::Index j = 0; j < Bz_.cols(); ++j) z(j) = channel_z(j, t, eps, own_noise(j, t));
}

template <typename Scalar>
void DrillStringPlant<Scalar>::disturbance(Scalar t, const Eigen::Ref<const Vector>& eps,
                                           const Eigen::Ref<const Vector>& noise, Eigen::Ref<Vector> z) const {
  for (Eigen::Index j = 0; j < Bz_.cols(); ++j) z(j) = channel_z(j, t, eps, noise(j));
}

template <typename Scalar>
void DrillStringPlant<Scalar>::noise(Scalar t, Eigen::Ref<Vector> w) const {
  for (Eigen::Index j = 0; j < Bz_.cols(); ++j) w(j) = own_noise(j, t);
}

template <typename Scalar>
void DrillStringPlant<Scalar>::rhs(Scalar t, const Eigen::Ref<const Vector>& eps, Scalar u_eps,
                                   Eigen::Ref<Vector> eps_dot) const {
  eps_dot.noalias() = A_ * eps;
  eps_dot(8) += B_(8) * u_eps;
  for (Eigen::Index j = 0; j < Bz_.cols(); ++j) {
    const int b = bodies_[static_cast<std::size_t>(j)];
    eps_dot(4 + b) += Bz_(4 + b, j) * channel_z(j, t, eps, own_noise(j, t));
  }
}

template <typename Scalar>
void DrillStringPlant<Scalar>::rhs(Scalar t, const Eigen::Ref<const Vector>& eps, const Eigen::Ref<const Vector>& u_eps,
                                   Eigen::Ref<Vector> eps_dot) const {
  rhs(t, eps, u_eps(0), eps_dot);
}

template <typename Scalar>
void DrillStringPlant<Scalar>::rhs(Scalar t, const Eigen::Ref<const Vector>& eps, Scalar u_eps,
                                   const Eigen::Ref<const Vector>& noise, Eigen::Ref<Vector> eps_dot) const {
  eps_dot.noalias() = A_ * eps;
  eps_dot(8) += B_(8) * u_eps;
  for (Eigen::Index j = 0; j < Bz_.cols(); ++j) {
    const int b = bodies_[static_cast<std::size_t>(j)];
    eps_dot(4 + b) += Bz_(4 + b, j) * channel_z(j, t, eps, noise(j));
  }
}

template <typename Scalar>
auto DrillStringPlant<Scalar>::frozen_at(Scalar t_phase) const -> DrillStringPlant {
  DrillStringPlant c(*this);
  for (auto& ch : c.s_.channels) {
    const FrictionParameters<Scalar> p = ch.params_at(t_phase);
    ch.schedule = {{Scalar(0), p}};
  }
  return c;
}

template <typename Scalar>
void DrillStringPlant<Scalar>::jacobian(Scalar t, const Eigen::Ref<const Vector>& eps, Eigen::Ref<Matrix> J) const {
  J = A_;
  if (s_.kind == DisturbanceKind::Sinusoid) return;
  for (std::size_t j = 0; j < s_.channels.size(); ++j) {
    const Eigen::Index jj = static_cast<Eigen::Index>(j);
    const int b = bodies_[j];
    J(4 + b, 4 + b) += Bz_(4 + b, jj) * friction_torque_slope(s_.channels[j].params_at(t), channel_speed(jj, eps));
  }
}

template <typename Scalar>
void DrillStringPlant<Scalar>::kink_functions(Scalar t, const Eigen::Ref<const Vector>& eps, Eigen::Ref<Vector> g) const {
  if (is_linear()) return;
  for (std::size_t j = 0; j < s_.channels.size(); ++j) {
    const Eigen::Index jj = static_cast<Eigen::Index>(j);
    const Scalar w = channel_speed(jj, eps);
    const Scalar wc = s_.channels[j].params_at(t).omega_c;
    g(2 * jj) = w - wc;
    g(2 * jj + 1) = w + wc;
  }
}

template <typename Scalar>
void DrillStringPlant<Scalar>::rhs_physical(Scalar t, const Eigen::Ref<const Vector>& x, Scalar u,
                                            Eigen::Ref<Vector> x_dot) const {
  x_dot.noalias() = A_ * x;
  x_dot(8) += B_(8) * u;
  for (Eigen::Index j = 0; j < Bz_.cols(); ++j) {
    const int b = bodies_[static_cast<std::size_t>(j)];
    Scalar Tj;
    if (s_.kind == DisturbanceKind::Sinusoid)
      Tj = s_.amplitude * std::sin(Scalar(2) * Scalar(3.14159265358979323846) * s_.frequency * t);
    else
      Tj = s_.channels[static_cast<std::size_t>(j)].torque(t, x(4 + b));
    x_dot(4 + b) += Bz_(4 + b, j) * Tj;
  }
}

template <typename Scalar>
DrillStringMetricWeights<Scalar> DrillStringPlant<Scalar>::metric_weights() const {
  DrillStringMetricWeights<Scalar> w;
  w.Q_x = thesis_design<Scalar>(disturbance_size()).Q;
  w.R_dc = p_.R_dc;
  w.u_offset = u_d_;
  return w;
}

template <typename Scalar>
Scalar DrillStringPlant<Scalar>::own_noise(Eigen::Index j, Scalar t) const {
  return s_.kind == DisturbanceKind::Sinusoid ? Scalar(0) : s_.channels[static_cast<std::size_t>(j)].noise_at(t);
}

template <typename Scalar>
Scalar DrillStringPlant<Scalar>::channel_z(Eigen::Index j, Scalar t, const Eigen::Ref<const Vector>& eps,
                                           Scalar noise) const {
  if (s_.kind == DisturbanceKind::Sinusoid)
    return s_.amplitude * std::sin(Scalar(2) * Scalar(3.14159265358979323846) * s_.frequency * t) + noise;
  return friction_torque(s_.channels[static_cast<std::size_t>(j)].params_at(t), channel_speed(j, eps)) + noise -
         T_ref_(j);
}

}  // namespace plants
}  // namespace adastab
