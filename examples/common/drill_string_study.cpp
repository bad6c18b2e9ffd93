// examples/common/drill_string_study.cpp -- the drill-string study of thesis
// Sec. 5.1 (drill_string_study.hpp has the wiring, the controllers and the
// metrics): the CVODE wiring, the controllers, the runs, the report, the CSV
// files and the spectral sweep.
#include "drill_string_study.hpp"

#include "adastab/baseline/lqg.hpp"
#include "adastab/baseline/lqr.hpp"
#include "adastab/control/ar_lqr_finite.hpp"
#include "adastab/control/ar_lqr_infinite.hpp"
#include "adastab/discretize/zoh.hpp"
#include "adastab/estimate/kalman.hpp"
#include "adastab/plants/drill_string.hpp"
#include "adastab/simulate/function_controller.hpp"
#include "adastab/simulate/loop.hpp"
#include "adastab/simulate/metrics.hpp"
#include "adastab/simulate/nonlinear_plant.hpp"

namespace adastab_examples {
namespace drill {

const std::vector<std::string>& scenario_names() {
  static const std::vector<std::string> v = adastab::plants::drill_string_scenario_names();
  return v;
}

const std::vector<std::string>& controller_names() {
  static const std::vector<std::string> v{"ar_lqr_finite", "ar_lqr_infinite", "lqg", "lqr", "constant_voltage"};
  return v;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

const std::vector<std::string>& state_names() {
  static const std::vector<std::string> v{"eps_phi0", "eps_phi1", "eps_phi2", "eps_phi3", "eps_w0",
                                          "eps_w1",   "eps_w2",   "eps_w3",   "eps_TD"};
  return v;
}

void Settings::validate() const {
  auto finite_pos = [](const char* opt, double v) {
    if (!(std::isfinite(v) && v > 0))
      throw UsageError(std::string(opt) + " must be finite and > 0 (got " + fmt(v) + ")");
  };
  finite_pos("--h", h);
  if (n_max < 1) throw UsageError("--n-max must be >= 1 (got " + std::to_string(n_max) + ")");
  if (S < n_max + 1)
    throw UsageError("--S must be >= n_max + 1 = " + std::to_string(n_max + 1) + " (got " + std::to_string(S) +
                     ")");
  if (S_min < 2 * n_max + 1)
    throw UsageError("--S-min must be >= 2 n_max + 1 = " + std::to_string(2 * n_max + 1) +
                     " (the identifier needs that many samples for its first model; got " +
                     std::to_string(S_min) + ")");
  if (S_min > S)
    throw UsageError("--S-min (" + std::to_string(S_min) + ") must be <= --S (" + std::to_string(S) + ")");
  if (horizon < 1) throw UsageError("--horizon (i_T) must be >= 1 (got " + std::to_string(horizon) + ")");
  if (!(std::isfinite(beta) && beta > 0 && beta < 1)) throw UsageError("--beta must be in (0, 1) (got " + fmt(beta) + ")");
  if (!(std::isfinite(duration) && duration >= 0))
    throw UsageError("--duration must be finite and >= 0 (0: the scenario's; got " + fmt(duration) + ")");
  if (duration > 0 && duration < h)
    throw UsageError("--duration must be at least one sample --h (got " + fmt(duration) + ")");
  if (!(std::isfinite(z_noise_std) && z_noise_std >= 0))
    throw UsageError("--z-noise-std must be finite and >= 0 (got " + fmt(z_noise_std) + ")");
  finite_pos("--rtol", rtol);
  finite_pos("--atol", atol);
  finite_pos("--divergence-threshold", divergence_threshold);
  finite_pos("settle_tolerance", settle_tolerance);
  finite_pos("tail_window", tail_window);
  if (csv_stride < 1) throw UsageError("--csv-stride must be >= 1 (got " + std::to_string(csv_stride) + ")");
  auto pos_or_unset = [](const char* opt, double v) {
    if (!std::isnan(v) && !(std::isfinite(v) && v > 0))
      throw UsageError(std::string(opt) + " must be finite and > 0 (got " + fmt(v) + ")");
  };
  pos_or_unset("--c-v2", c_v2);
  pos_or_unset("--T-B2", T_B2);
  pos_or_unset("--switch-time", switch_time);
  finite_pos("--lqg-V", lqg_V);
  finite_pos("--lqg-W", lqg_W);
  if (sweep_points < 1) throw UsageError("--sweep-points must be >= 1");
  finite_pos("--sweep-f-min", sweep_f_min);
  finite_pos("--sweep-f-max", sweep_f_max);
  if (sweep_f_max < sweep_f_min) throw UsageError("--sweep-f-max must be >= --sweep-f-min");
  if (sweep_points == 1 && sweep_f_max != sweep_f_min)
    throw UsageError("--sweep-points must be >= 2 when --sweep-f-max > --sweep-f-min");
  if (!(std::isfinite(sweep_amplitude) && sweep_amplitude >= 0))
    throw UsageError("--sweep-amplitude must be finite and >= 0");
  if (!(std::isfinite(sweep_settle_min) && sweep_settle_min >= 0))
    throw UsageError("--sweep-settle must be finite and >= 0");
  if (!(std::isfinite(noise_hold) && noise_hold >= 0))
    throw UsageError("--noise-hold must be finite and >= 0 (got " + fmt(noise_hold) + ")");
  if (noise_hold > 0) {
    const double r = noise_hold / h;
    if (std::abs(r - std::round(r)) > 1e-9 * std::max(1.0, r) || std::round(r) < 1)
      throw UsageError("--noise-hold must be an integer multiple of --h (got " + fmt(noise_hold) + " s, h = " +
                       fmt(h) + " s)");
  }
}

adastab::identify::SlidingArOptions<double> Settings::identifier() const {
  adastab::identify::SlidingArOptions<double> o;
  o.capacity = S;
  o.min_samples = S_min;
  o.n_max = n_max;
  return o;
}

adastab::plants::SpectralSweep<double> Settings::sweep() const {
  adastab::plants::SpectralSweep<double> s;
  s.f_min = sweep_f_min;
  s.f_max = sweep_f_max;
  s.points = sweep_points;
  s.amplitude = sweep_amplitude;
  s.settle_time_min = sweep_settle_min;
  return s;
}

nlohmann::json Settings::to_json() const {
  nlohmann::json j = {{"h", h},
          {"S", S},
          {"S_min", S_min},
          {"n_max", n_max},
          {"i_T", horizon},
          {"beta", beta},
          {"duration", duration},
          {"rtol", rtol},
          {"atol", atol},
          {"z_noise_std", z_noise_std},
          {"divergence_threshold", divergence_threshold},
          {"settle_tolerance", settle_tolerance},
          {"tail_window", tail_window},
          {"noise_seed", noise_seed},
          {"noise_hold", noise_hold > 0 ? noise_hold : h},
          {"limits", limits_on_error ? "error" : "absolute"},
          {"Q", "blkdiag(I_8, 0)"},
          {"R", 1e-4},
          {"lqg_V", std::to_string(lqg_V) + " I_9"},
          {"lqg_W", lqg_W},
          {"c_v2", std::isnan(c_v2) ? nlohmann::json(nullptr) : nlohmann::json(c_v2)},
          {"T_B2", std::isnan(T_B2) ? nlohmann::json(nullptr) : nlohmann::json(T_B2)},
          {"switch_time", std::isnan(switch_time) ? nlohmann::json(nullptr) : nlohmann::json(switch_time)}};
  j["faults"] = fault_specs;
  return j;
}

adastab::plants::DrillStringScenario<double> make_scenario(const std::string& name, const Settings& s) {
  if (std::find(scenario_names().begin(), scenario_names().end(), name) == scenario_names().end())
    throw UsageError("unknown scenario '" + name + "' (known: " + join(scenario_names()) + ")");
  auto sc = adastab::plants::drill_string_scenario<double>(name, s.noise_seed);
  if (s.duration > 0) sc.duration = s.duration;
  for (auto& ch : sc.channels) ch.noise_hold = s.noise_hold > 0 ? s.noise_hold : s.h;
  if (name == "switched_friction") {
    auto& stage2 = sc.channels.at(0).schedule.at(1);
    if (!std::isnan(s.c_v2)) stage2.params.c_v = s.c_v2;
    if (!std::isnan(s.T_B2)) stage2.params.T_B = s.T_B2;
    if (!std::isnan(s.switch_time)) stage2.t_start = s.switch_time;
  }
  return sc;
}

namespace {

/// The engine's view of a DrillStringPlant: a NonlinearPlant whose dynamics
/// call the frozen phase in force (see the header comment). Heap-held and
/// not movable: the callbacks point into it.
struct Wiring {
  DsPlant plant;
  std::vector<DsPlant> phases;      ///< frozen at 0 and at each event time
  std::vector<double> event_times;  ///< switch instants inside (0, duration)
  std::size_t active = 0;
  std::unique_ptr<adastab::simulate::NonlinearPlant<double>> np;

  Wiring(const DsPlant& p, const Settings& s) : plant(p) {
    phases.push_back(plant.frozen_at(0.0));
    for (double te : plant.event_times()) {
      event_times.push_back(te);
      phases.push_back(plant.frozen_at(te));
    }
    adastab::simulate::CvodeOptions o;
    o.relative_tolerance = s.rtol;
    o.absolute_tolerance = s.atol;
    using CR = Eigen::Ref<const Vec>;
    const Eigen::Index nd = plant.disturbance_size();
    np = std::make_unique<adastab::simulate::NonlinearPlant<double>>(
        9, 1, nd, 0,
        [this](double t, const CR& x, const CR& u, const CR& w, Eigen::Ref<Vec> dx) {
          phases[active].rhs(t, x, u(0), w, dx);
        },
        [](double, const CR&, const CR&, const CR&, Eigen::Ref<Vec>) {}, o);
    np->set_jacobian([this](double t, const CR& x, const CR&, const CR&, Eigen::Ref<Mat> J) {
      phases[active].jacobian(t, x, J);
    });
    np->set_state(plant.initial_error_state());
  }
  Wiring(const Wiring&) = delete;
  Wiring& operator=(const Wiring&) = delete;
};

}  // namespace

Vec control_lower(const DsPlant& p, const Settings& s) {
  return Vec::Constant(1, s.limits_on_error ? p.parameters().u_min : p.u_eps_min());
}

Vec control_upper(const DsPlant& p, const Settings& s) {
  return Vec::Constant(1, s.limits_on_error ? p.parameters().u_max : p.u_eps_max());
}

std::unique_ptr<Controller> make_controller(const std::string& name, const DsPlant& plant,
                                            const Settings& s) {
  const Eigen::Index nd = plant.disturbance_size();
  const auto design = adastab::plants::thesis_design<double>(nd);
  std::unique_ptr<Controller> c;
  if (name == "ar_lqr_finite") {
    adastab::control::ArLqrFiniteOptions<double> o;
    o.identifier = {s.identifier()};
    o.horizon = s.horizon;
    // The reproduction of Sec. 5.3 runs the literal Algorithm 3.3 (no limit
    // on the extrapolation of the identified model; the library's default
    // limit is 1e3), so that its numbers stay those of the thesis' algorithm.
    o.max_disturbance_growth = std::numeric_limits<double>::infinity();
    c = std::make_unique<adastab::control::ArLqrFinite<double>>(plant.A(), plant.B(), plant.Bz(), s.h, design.Q,
                                                                design.R, o);
  } else if (name == "ar_lqr_infinite") {
    adastab::control::ArLqrInfiniteOptions<double> o;
    o.identifier = {s.identifier()};
    o.beta = s.beta;
    c = std::make_unique<adastab::control::ArLqrInfinite<double>>(plant.A(), plant.B(), plant.Bz(), s.h, design.Q,
                                                                  design.R, o);
  } else if (name == "lqg") {
    const auto d = adastab::discretize::zoh(plant.A(), plant.B(), plant.Bz(), s.h);
    auto noise = adastab::estimate::drill_string_covariances(d.Bzd, 9);
    noise.V *= s.lqg_V / 5.5;  // Eq. (5.29): V = 5.5 I_9, W = 1 unless overridden
    noise.W *= s.lqg_W;
    const auto model = adastab::estimate::full_state_model(d.Ad, d.Bd, noise);
    adastab::baseline::LqgOptions<double> o;
    o.measurement_source = adastab::baseline::LqgMeasurementSource::State;
    o.ignored_disturbance_channels = nd;  // the loop passes the friction; the LQG does not use it (Eq. (5.23))
    c = std::make_unique<adastab::baseline::Lqg<double>>(model, design.Q, design.R, o);
  } else if (name == "lqr") {
    const auto d = adastab::discretize::zoh(plant.A(), plant.B(), plant.Bz(), s.h);
    adastab::baseline::LqrOptions<double> o;
    o.disturbance_size = nd;
    c = std::make_unique<adastab::baseline::Lqr<double>>(d.Ad, d.Bd, design.Q, design.R, o);
  } else if (name == "constant_voltage") {
    c = std::make_unique<adastab::simulate::FunctionController<double>>(
        9, 1, [](const adastab::ControllerInput<double>&, Eigen::Ref<Vec> u) { u.setZero(); }, nd, 0, 0,
        "ConstantVoltage");
  } else {
    throw UsageError("unknown controller '" + name + "' (known: " + join(controller_names()) + ")");
  }
  c->set_saturation(control_lower(plant, s), control_upper(plant, s));
  return c;
}

namespace detail {
double nan() { return std::numeric_limits<double>::quiet_NaN(); }

// Cumulative J_x at the recorded instant nearest to t (linear in the record).
double J_x_at(const adastab::simulate::SimulationResult<double>& r, double t) {
  const auto tt = r.record.time();
  const auto J = r.record.state_cost();
  Eigen::Index k = 0;
  while (k + 1 < tt.size() && tt(k + 1) <= t + 1e-9) ++k;
  return J(k);
}
}  // namespace detail

void compute_metrics(RunResult& r, const Settings& s) {
  using detail::nan;
  const auto& rec = r.sim.record;
  auto& m = r.metrics;
  m["update_time_mean_us"] = r.sim.update_time_mean_us;
  m["update_time_max_us"] = r.sim.update_time_max_us;
  if (rec.empty()) {
    for (const char* k : {"J_x", "E_u", "settling_time_s", "J_x_tail", "peak_to_peak_eps_phi0_rad",
                          "peak_to_peak_eps_phi3_rad", "max_abs_eps_phi0_rad"})
      m[k] = nan();
    return;
  }
  const auto total = adastab::simulate::total_cost(r.sim);
  m["J_x"] = total.J_x;
  m["E_u"] = total.E_u;
  m["t_end_s"] = total.t_end;
  const auto t = rec.time();
  const auto X = rec.states();
  const Eigen::Index N = rec.size();
  // settling: the last instant with max |eps_0..7| > tol
  Eigen::Index last_bad = -1;
  double max_phi0 = 0;
  for (Eigen::Index k = 0; k < N; ++k) {
    const double e = X.row(k).head(8).cwiseAbs().maxCoeff();
    if (e > s.settle_tolerance) last_bad = k;
    max_phi0 = std::max(max_phi0, std::abs(X(k, 0)));
  }
  m["max_abs_eps_phi0_rad"] = max_phi0;
  if (last_bad == N - 1 || !r.sim.completed())
    m["settling_time_s"] = nan();
  else
    m["settling_time_s"] = last_bad < 0 ? t(0) : t(last_bad + 1);
  // tail window
  const double t_end = t(N - 1);
  const double t_from = std::max(t(0), t_end - s.tail_window);
  m["J_x_tail"] = total.J_x - detail::J_x_at(r.sim, t_from);
  double lo0 = std::numeric_limits<double>::infinity(), hi0 = -lo0, lo3 = lo0, hi3 = -lo0;
  for (Eigen::Index k = 0; k < N; ++k) {
    if (t(k) < t_from - 1e-9) continue;
    lo0 = std::min(lo0, X(k, 0)), hi0 = std::max(hi0, X(k, 0));
    lo3 = std::min(lo3, X(k, 3)), hi3 = std::max(hi3, X(k, 3));
  }
  m["peak_to_peak_eps_phi0_rad"] = hi0 - lo0;
  m["peak_to_peak_eps_phi3_rad"] = hi3 - lo3;
  if (std::isfinite(r.switch_time) && r.switch_time <= t_end) {
    const auto c = adastab::simulate::cost_at(r.sim, r.switch_time);
    m["J_x_at_switch"] = c.J_x;
    m["E_u_at_switch"] = c.E_u;
    const double st = m["settling_time_s"];
    m["settling_after_switch_s"] = std::isfinite(st) ? std::max(0.0, st - r.switch_time) : nan();
  }
  m["fallback_updates"] = rec.size() ? rec.fallback().sum() : 0.0;
  m["saturated_updates"] = r.saturated.size() ? r.saturated.sum() : 0.0;
  // rho(A_z) of the identified disturbance model (AR controllers only).
  const auto& diag = r.sim.diagnostics;
  const auto order = diag.ar_order();
  const auto rho = diag.disturbance_model_radius();
  double max_rho = nan();
  for (Eigen::Index k = 0; k < diag.size(); ++k)
    if (order(k) > 0) max_rho = std::isnan(max_rho) ? rho(k) : std::max(max_rho, rho(k));
  m["max_rho_Az"] = max_rho;
  // First instant with a clearly unstable identified model (rho(A_z) > 1.1):
  // the finite-horizon gain sums A_z^j over i_T steps (Eq. (3.28)).
  m["t_unstable_model_s"] = nan();
  for (Eigen::Index k = 0; k < diag.size() && k < t.size(); ++k)
    if (order(k) > 0 && rho(k) > 1.1) {
      m["t_unstable_model_s"] = t(k);
      break;
    }
  m["wall_time_s"] = r.wall_time_s;
}

RunResult run(const std::string& scenario, const std::string& controller, const Settings& s) {
  const auto t0 = std::chrono::steady_clock::now();
  RunResult r;
  r.scenario = scenario;
  r.controller = controller;
  const auto sc = make_scenario(scenario, s);
  r.notes = sc.notes;
  DsPlant plant(adastab::plants::DrillStringParameters<double>(), sc);
  for (const auto& ch : sc.channels) r.disturbance_names.push_back(ch.name);
  r.u_d = plant.u_d();
  auto w = std::make_unique<Wiring>(plant, s);
  auto c = make_controller(controller, plant, s);
  const auto weights = plant.metric_weights();

  adastab::simulate::LoopOptions<double> o;
  o.faults = s.faults;
  o.sample_time = s.h;
  o.end_time = plant.duration();
  o.disturbance_hold = adastab::simulate::DisturbanceHold::ZeroOrder;
  o.u_min = control_lower(plant, s);
  o.u_max = control_upper(plant, s);
  o.Q = weights.Q_x;
  o.R = Mat::Constant(1, 1, 1.0 / weights.R_dc);
  o.u_offset = Vec::Constant(1, weights.u_offset);
  o.divergence_threshold = s.divergence_threshold;
  if (s.z_noise_std > 0) o.disturbance_noise_std = Vec::Constant(1, s.z_noise_std);
  o.noise_seed = s.noise_seed;
  o.show_progress = s.show_progress;
  o.progress_label = "drill_string " + scenario + " " + controller;
  adastab::simulate::SampledDataLoop<double> loop(*w->np, *c, o);
  Wiring* wp = w.get();
  loop.set_disturbance([wp](double t, Eigen::Ref<Vec> z) { wp->plant.noise(t, z); });
  using CR = Eigen::Ref<const Vec>;
  loop.set_disturbance_sensor([wp](double t, const CR& x, const CR& noise, Eigen::Ref<Vec> d) {
    wp->phases[wp->active].disturbance(t, x, noise, d);
  });
  for (std::size_t i = 0; i < w->event_times.size(); ++i) {
    loop.add_parameter_change(
        w->event_times[i], [wp, i](adastab::simulate::Plant<double>&) { wp->active = i + 1; },
        "friction switch");
  }
  if (!w->event_times.empty()) r.switch_time = w->event_times.front();
  const Eigen::Index rows = loop.steps() + 1;
  r.saturated = Vec::Zero(rows);
  Controller* cp = c.get();
  RunResult* rp = &r;
  loop.set_observer([cp, rp, rows](Eigen::Index k, double, const Vec&, const Vec&) {
    if (k >= rows) return;
    rp->saturated(k) = cp->diagnostics().saturated ? 1.0 : 0.0;
  });
  r.sim = loop.run();
  {
    const Eigen::Index n = r.sim.record.size();
    if (n >= 2) r.saturated(n - 1) = r.saturated(n - 2);
    r.saturated.conservativeResize(n);
  }
  if (!r.sim.completed())
    r.status = std::string(adastab::simulate::to_string(r.sim.status)) + ": " + r.sim.message;
  // The measured disturbance of each row (what the AR-LQR identified).
  r.z = r.sim.record.measured_disturbances();
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  compute_metrics(r, s);
  return r;
}

std::optional<double> thesis(const std::string& scenario, const std::string& controller,
                             const std::string& metric) {
  const auto* f = adastab::plants::find_drill_string_thesis_figure(scenario, controller, metric);
  if (!f && metric == "update_time_mean_us")
    f = adastab::plants::find_drill_string_thesis_figure("all", controller, metric);
  if (!f) return std::nullopt;
  return f->value;
}

Run to_run(const RunResult& r) {
  Run out;
  out.scenario = r.scenario;
  out.controller = r.controller;
  out.metrics = r.metrics;
  out.status = r.status;
  out.fallback_rates = fallback_rates(r.sim.diagnostics.fallback_shares());
  add_fault_metrics(out.metrics, r.sim);
  return out;
}

void write_csv(const std::string& path, const RunResult& r, int stride) {
  AtomicOutputFile out(path);
  std::ostream& f = out.stream();
  const auto& rec = r.sim.record;
  f << "t";
  for (const auto& n : state_names()) f << "," << n;
  f << ",u_eps,u";
  for (const auto& n : r.disturbance_names) f << ",T_eps_" << n;
  for (const auto& n : r.disturbance_names) f << ",noise_" << n;
  f << ",J_x,E_u,fallback,saturated";
  write_diagnostics_header(f, r.sim);
  f << "\n";
  f << std::setprecision(10);
  const auto t = rec.time();
  const auto X = rec.states();
  const auto U = rec.inputs();
  const auto W = rec.disturbances();
  for (Eigen::Index k = 0; k < rec.size(); ++k) {
    if (k % stride != 0 && k + 1 != rec.size()) continue;
    f << t(k);
    for (Eigen::Index i = 0; i < X.cols(); ++i) f << "," << X(k, i);
    f << "," << U(k, 0) << "," << U(k, 0) + r.u_d;
    for (Eigen::Index j = 0; j < r.z.cols(); ++j) f << "," << r.z(k, j);
    for (Eigen::Index j = 0; j < W.cols(); ++j) f << "," << W(k, j);
    f << "," << rec.state_cost()(k) << "," << rec.input_cost()(k) << "," << rec.fallback()(k);
    f << "," << (k < r.saturated.size() ? r.saturated(k) : 0.0);
    write_diagnostics_row(f, r.sim, k);
    f << "\n";
  }
  out.commit();
}

void print_report(std::ostream& os, const std::vector<RunResult>& runs, const Settings& s) {
  os << "Drill string (thesis Sec. 5.1): h = " << s.h << " s, n_max = " << s.n_max << ", S = " << s.S
     << ", S_min = " << s.S_min << ", i_T = " << s.horizon << "; Q = blkdiag(I_8, 0), R = 1e-4; LQG V = 5.5 I, W = 1\n";
  os << "CVODE rtol " << fmt(s.rtol) << ", atol " << fmt(s.atol) << "; sensor noise on the measured friction "
     << fmt(s.z_noise_std) << " N m (--z-noise-std); voltage limits on the "
     << (s.limits_on_error ? "error voltage u_eps" : "absolute voltage u_d + u_eps") << "\n";
  os << "J_x = int eps'Q eps dt (5.26); E_u = int u^2/R_DC dt (5.27) with the absolute voltage; "
        "settle = last time max|eps_0..7| > "
     << fmt(s.settle_tolerance) << "; tail = last " << fmt(s.tail_window) << " s\n\n";
  Table t({"scenario", "controller", "J_x", "thesis", "ratio", "E_u [J]", "thesis", "ratio", "settle [s]",
           "J_x tail", "upd mean [us]", "upd max [us]", "status"});
  for (const auto& r : runs) {
    const auto& m = r.metrics;
    auto g = [&](const char* k) {
      auto it = m.find(k);
      return it == m.end() ? detail::nan() : it->second;
    };
    const auto tj = thesis(r.scenario, r.controller, "J_x");
    const auto te = thesis(r.scenario, r.controller, "E_u");
    t.add({r.scenario, r.controller, fmt(g("J_x")), fmt(tj), ratio(g("J_x"), tj), fmt(g("E_u"), 5),
           te ? (std::string("~") + fmt(*te, 5)) : "-", ratio(g("E_u"), te), fmt(g("settling_time_s"), 3),
           fmt(g("J_x_tail"), 3), fmt(g("update_time_mean_us"), 3), fmt(g("update_time_max_us"), 3),
           r.status == "ok" ? "ok" : "STOPPED"});
  }
  t.print(os);

  // The thesis' comparison: adaptive vs LQG per scenario.
  auto find = [&](const std::string& sc, const std::string& c) -> const RunResult* {
    for (const auto& r : runs)
      if (r.scenario == sc && r.controller == c) return &r;
    return nullptr;
  };
  bool header = false;
  for (const auto& sc : scenario_names()) {
    const RunResult* a = find(sc, "ar_lqr_finite");
    const RunResult* l = find(sc, "lqg");
    if (!a || !l) continue;
    if (!header) {
      os << "\nAdaptive (ar_lqr_finite) vs LQG, J_x ratio (< 1: the adaptive controller is better):\n";
      header = true;
    }
    const double ra = a->metrics.at("J_x") / l->metrics.at("J_x");
    const auto ta = thesis(sc, "ar_lqr_finite", "J_x"), tl = thesis(sc, "lqg", "J_x");
    os << "  " << std::left << std::setw(18) << sc << std::right << " measured " << fmt(ra, 3);
    if (ta && tl) os << "   thesis " << fmt(*ta / *tl, 3) << " (" << fmt(*ta) << " / " << fmt(*tl) << ")";
    os << "\n";
  }
  for (const auto& r : runs) {
    if (r.scenario != "switched_friction") continue;
    const auto& m = r.metrics;
    if (!header) os << "\n";
    header = true;
    auto g = [&](const char* k) {
      auto it = m.find(k);
      return it == m.end() ? detail::nan() : it->second;
    };
    os << "  switched_friction " << std::left << std::setw(16) << r.controller << std::right
       << " J_x(1 s) " << fmt(g("J_x_at_switch")) << ", settles " << fmt(g("settling_after_switch_s"), 3)
       << " s after the switch, last " << fmt(s.tail_window) << " s: peak-to-peak eps_phi0 "
       << fmt(g("peak_to_peak_eps_phi0_rad"), 3) << " rad, eps_phi3 " << fmt(g("peak_to_peak_eps_phi3_rad"), 3)
       << " rad";
    if (r.controller == "lqg") os << " (thesis: LQG does not settle, 0.4 / 0.7 rad)";
    if (r.controller == "ar_lqr_finite") os << " (thesis: settles ~3 s after the switch)";
    os << "\n";
  }
  for (const auto& r : runs) {
    if (r.scenario == "two_frictions" && r.controller == "ar_lqr_finite")
      os << "  two_frictions ar_lqr_finite max |eps_phi0| " << fmt(r.metrics.at("max_abs_eps_phi0_rad"), 3)
         << " rad (thesis 2.4 rad near 0.8 s)\n";
  }
  // Interpretation notes, once per scenario.
  std::vector<std::string> seen;
  for (const auto& r : runs) {
    if (r.notes.empty() || std::find(seen.begin(), seen.end(), r.scenario) != seen.end()) continue;
    seen.push_back(r.scenario);
    if (seen.size() == 1) os << "\nNotes:\n";
    os << "  " << r.scenario << ": " << r.notes << "\n";
  }
  bool warned = false;
  for (const auto& r : runs) {
    const auto it = r.metrics.find("t_unstable_model_s");
    if (it == r.metrics.end() || !std::isfinite(it->second)) continue;
    if (!warned) os << "\nUnstable identified disturbance models (rho(A_z) > 1.1; see docs/reproduction_drill_string.md):\n";
    warned = true;
    os << "  " << r.scenario << " / " << r.controller << ": first at t = " << fmt(it->second, 4)
       << " s, max rho(A_z) = " << fmt(r.metrics.at("max_rho_Az"), 3) << ", " << fmt(r.metrics.at("saturated_updates"))
       << " saturated updates\n";
  }
  bool stopped = false;
  for (const auto& r : runs)
    if (r.status != "ok") {
      if (!stopped) os << "\nStopped runs (partial results above):\n";
      stopped = true;
      os << "  " << r.scenario << " / " << r.controller << ": " << r.status << "\n";
    }
}

SweepPoint run_sweep_point(double f, const std::string& controller, const Settings& s) {
  const auto sw = s.sweep();
  const auto sc = adastab::plants::spectral_sweep_scenario(sw, f);
  DsPlant plant(adastab::plants::DrillStringParameters<double>(), sc);
  auto w = std::make_unique<Wiring>(plant, s);
  auto c = make_controller(controller, plant, s);
  adastab::simulate::LoopOptions<double> o;
  o.sample_time = s.h;
  o.end_time = plant.duration();
  o.disturbance_hold = adastab::simulate::DisturbanceHold::ZeroOrder;
  o.u_min = control_lower(plant, s);
  o.u_max = control_upper(plant, s);
  o.Q = plant.metric_weights().Q_x;
  o.R = Mat::Constant(1, 1, 1.0 / plant.parameters().R_dc);
  o.divergence_threshold = s.divergence_threshold;
  o.show_progress = false;
  adastab::simulate::SampledDataLoop<double> loop(*w->np, *c, o);
  Wiring* wp = w.get();
  loop.set_disturbance([wp](double t, Eigen::Ref<Vec> z) { wp->plant.noise(t, z); });
  using CR = Eigen::Ref<const Vec>;
  loop.set_disturbance_sensor([wp](double t, const CR& x, const CR& noise, Eigen::Ref<Vec> d) {
    wp->phases[wp->active].disturbance(t, x, noise, d);
  });
  const auto res = loop.run();
  SweepPoint p;
  p.f = f;
  p.controller = controller;
  p.update_time_mean_us = res.update_time_mean_us;
  p.update_time_max_us = res.update_time_max_us;
  if (!res.completed()) {
    p.status = std::string(adastab::simulate::to_string(res.status)) + ": " + res.message;
    p.amplitude.setConstant(detail::nan());
    return p;
  }
  const Vec t = res.record.time();
  const double t_from = sw.settle_time(f);
  for (int i = 0; i < 8; ++i) {
    const Vec y = res.record.states().col(i);
    p.amplitude(i) = adastab::plants::steady_state_amplitude<double>(t, y, f, t_from);
  }
  return p;
}

std::vector<SweepPoint> run_sweep(const std::vector<std::string>& controllers, const Settings& s,
                                  std::ostream* progress) {
  std::vector<SweepPoint> out;
  const auto freqs = s.sweep().frequencies();
  for (const auto& c : controllers) {
    if (c == "constant_voltage") continue;  // the open-loop plant has a free rotation: no steady state
    for (double f : freqs) {
      out.push_back(run_sweep_point(f, c, s));
      if (progress && adastab::simulate::stderr_is_terminal())
        *progress << "\rspectral sweep " << c << ": f = " << fmt(f, 3) << " Hz   " << std::flush;
    }
  }
  if (progress && adastab::simulate::stderr_is_terminal()) *progress << "\n";
  return out;
}

const std::vector<std::string>& sweep_signal_names() {
  static const std::vector<std::string> v{"phi0", "phi1", "phi2", "phi3", "w0", "w1", "w2", "w3"};
  return v;
}

void write_sweep_csv(const std::string& path, const std::vector<SweepPoint>& pts) {
  AtomicOutputFile out(path);
  std::ostream& f = out.stream();
  f << "f_Hz,controller";
  for (const auto& n : sweep_signal_names()) f << ",amp_" << n;
  f << ",status\n" << std::setprecision(10);
  for (const auto& p : pts) {
    f << p.f << "," << p.controller;
    for (int i = 0; i < 8; ++i) f << "," << p.amplitude(i);
    f << "," << (p.status == "ok" ? "ok" : "stopped") << "\n";
  }
  out.commit();
}

std::vector<Run> sweep_runs(const std::vector<SweepPoint>& pts) {
  std::vector<Run> out;
  for (const auto& p : pts) {
    Run r;
    r.scenario = "spectral_sweep";
    r.controller = p.controller;
    r.status = p.status;
    r.metrics["f_Hz"] = p.f;
    for (int i = 0; i < 8; ++i) r.metrics["amp_" + sweep_signal_names()[static_cast<std::size_t>(i)]] = p.amplitude(i);
    r.metrics["update_time_mean_us"] = p.update_time_mean_us;
    r.metrics["update_time_max_us"] = p.update_time_max_us;
    out.push_back(std::move(r));
  }
  return out;
}

void print_sweep_report(std::ostream& os, const std::vector<SweepPoint>& pts, const Settings& s) {
  os << "\nSpectral sweep (Figs. 5.15-5.16): torque " << fmt(s.sweep_amplitude) << " N m sin(2 pi f t) at the bit, "
     << "linear model (5.4) steered to the origin; steady-state amplitudes\n";
  std::vector<std::string> ctrls;
  for (const auto& p : pts)
    if (std::find(ctrls.begin(), ctrls.end(), p.controller) == ctrls.end()) ctrls.push_back(p.controller);
  std::vector<std::string> header{"f [Hz]"};
  const int sig[4] = {1, 5, 3, 7};
  const char* sn[4] = {"phi1", "phi1'", "phi3", "phi3'"};
  for (const auto& c : ctrls)
    for (int i = 0; i < 4; ++i) header.push_back(c + " " + sn[i]);
  const bool both = std::find(ctrls.begin(), ctrls.end(), "ar_lqr_finite") != ctrls.end() &&
                    std::find(ctrls.begin(), ctrls.end(), "lqg") != ctrls.end();
  if (both)
    for (int i = 0; i < 4; ++i) header.push_back(std::string("AR/LQG ") + sn[i]);
  Table t(header);
  std::vector<double> freqs;
  for (const auto& p : pts)
    if (std::find(freqs.begin(), freqs.end(), p.f) == freqs.end()) freqs.push_back(p.f);
  auto get = [&](double f, const std::string& c) -> const SweepPoint* {
    for (const auto& p : pts)
      if (p.f == f && p.controller == c) return &p;
    return nullptr;
  };
  for (double f : freqs) {
    std::vector<std::string> row{fmt(f, 3)};
    for (const auto& c : ctrls) {
      const SweepPoint* p = get(f, c);
      for (int i = 0; i < 4; ++i) row.push_back(p ? fmt(p->amplitude(sig[i]), 3) : "-");
    }
    if (both) {
      const SweepPoint* a = get(f, "ar_lqr_finite");
      const SweepPoint* l = get(f, "lqg");
      for (int i = 0; i < 4; ++i)
        row.push_back(a && l ? fmt(a->amplitude(sig[i]) / l->amplitude(sig[i]), 3) : "-");
    }
    t.add(row);
  }
  t.print(os);
  os << "Thesis (qualitative): below 1 Hz the adaptive scheme is 2-10 times better (10-fold for phi1' at 0.1 Hz); "
        "in 1-2.5 Hz the LQG gives smaller phi1 amplitudes while phi3 stays lower with the adaptive scheme; "
        "above 10 Hz both coincide.\n";
}

const std::vector<std::string>& sweep_parameter_names() {
  static const std::vector<std::string> v{"c_v2", "T_B2", "switch_time", "lqg_V", "lqg_W"};
  return v;
}

Settings with_parameter(const Settings& s, const std::string& parameter, double value) {
  if (!(std::isfinite(value) && value > 0))
    throw UsageError("--sweep-values: " + parameter + " must be finite and > 0 (got " + fmt(value) + ")");
  Settings o = s;
  if (parameter == "c_v2") o.c_v2 = value;
  else if (parameter == "T_B2") o.T_B2 = value;
  else if (parameter == "switch_time") o.switch_time = value;
  else if (parameter == "lqg_V") o.lqg_V = value;
  else if (parameter == "lqg_W") o.lqg_W = value;
  else throw UsageError("unknown --sweep-parameter '" + parameter + "' (known: " + join(sweep_parameter_names()) + ")");
  o.validate();
  return o;
}

std::vector<ParameterSweepPoint> run_parameter_sweep(const std::string& parameter, const std::vector<double>& values,
                                                     const std::vector<std::string>& controllers, const Settings& s,
                                                     std::ostream* progress) {
  std::vector<ParameterSweepPoint> pts;
  for (double v : values) {
    const Settings sv = with_parameter(s, parameter, v);
    for (const auto& c : controllers) {
      if (progress) *progress << "drill_string: " << parameter << " = " << fmt(v) << ", " << c << "\n";
      ParameterSweepPoint p;
      p.parameter = parameter;
      p.value = v;
      p.run = run("switched_friction", c, sv);
      pts.push_back(std::move(p));
    }
  }
  return pts;
}

void print_parameter_sweep_report(std::ostream& os, const std::vector<ParameterSweepPoint>& pts, const Settings& s) {
  if (pts.empty()) return;
  os << "\nswitched_friction with one printed datum changed (--sweep-parameter " << pts.front().parameter
     << "); thesis LQG: J_x 90.28, a small oscillation of 0.4 / 0.7 rad peak to peak (phi0 / phi3) that does not settle\n";
  Table t({pts.front().parameter, "controller", "J_x", "E_u", "p2p eps_phi0 [rad]", "p2p eps_phi3 [rad]",
           "settled after switch [s]", "status"});
  for (const auto& p : pts) {
    const auto& m = p.run.metrics;
    auto get = [&](const char* k) { return m.count(k) ? m.at(k) : detail::nan(); };
    t.add({fmt(p.value), p.run.controller, fmt(get("J_x")), fmt(get("E_u")), fmt(get("peak_to_peak_eps_phi0_rad"), 3),
           fmt(get("peak_to_peak_eps_phi3_rad"), 3), fmt(get("settling_after_switch_s"), 3), p.run.status});
  }
  t.print(os);
  os << "  peak to peak over the last " << fmt(s.tail_window) << " s of the run\n";
}

void write_parameter_sweep_csv(const std::string& path, const std::vector<ParameterSweepPoint>& pts) {
  AtomicOutputFile out(path);
  std::ostream& f = out.stream();
  f << "parameter,value,controller,status_ok,J_x,E_u,p2p_eps_phi0_rad,p2p_eps_phi3_rad,settling_after_switch_s\n"
    << std::setprecision(10);
  for (const auto& p : pts) {
    const auto& m = p.run.metrics;
    auto get = [&](const char* k) { return m.count(k) ? m.at(k) : detail::nan(); };
    f << p.parameter << ',' << p.value << ',' << p.run.controller << ',' << (p.run.status == "ok" ? 1 : 0) << ','
      << get("J_x") << ',' << get("E_u") << ',' << get("peak_to_peak_eps_phi0_rad") << ','
      << get("peak_to_peak_eps_phi3_rad") << ',' << get("settling_after_switch_s") << '\n';
  }
  out.commit();
}

}  // namespace drill
}  // namespace adastab_examples
