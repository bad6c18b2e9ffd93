// examples/common/oscillators_study.cpp -- the damaged-oscillators study of
// thesis Sec. 5.4 (oscillators_study.hpp has the scenario, the controllers and
// the metrics): settings checks, the engine run, the report and the CSV files.
#include "oscillators_study.hpp"

#include <algorithm>
#include <optional>

#include "adastab/control/policy_iteration.hpp"
#include "adastab/plants/damaged_oscillators.hpp"
#include "adastab/simulate/function_controller.hpp"
#include "adastab/simulate/linear_plant.hpp"
#include "adastab/simulate/loop.hpp"
#include "adastab/simulate/metrics.hpp"

namespace adastab_examples {
namespace oscillators {

const std::vector<std::string>& scenario_names() {
  static const std::vector<std::string> v{"stiffness_loss"};
  return v;
}

const std::vector<std::string>& controller_names() {
  static const std::vector<std::string> v{"policy_iteration", "lqr"};
  return v;
}

void Settings::validate() const {
  auto finite_pos = [](const char* opt, double v) {
    if (!(std::isfinite(v) && v > 0)) throw UsageError(std::string(opt) + " must be finite and > 0 (got " + fmt(v) + ")");
  };
  finite_pos("--h", h);
  if (measurements < 10)
    throw UsageError("--N must be >= n(n+1)/2 = 10 (the unknowns of the value function; got " +
                     std::to_string(measurements) + ")");
  if (substeps < 1) throw UsageError("--substeps must be >= 1 (got " + std::to_string(substeps) + ")");
  finite_pos("--Ts", Ts);
  if (!(std::isfinite(T_end) && T_end > Ts))
    throw UsageError("--T-end must be finite and > --Ts (got T_end = " + fmt(T_end) + ", Ts = " + fmt(Ts) + ")");
  finite_pos("--k3", k3);
  if (!(std::isfinite(k3_damaged) && k3_damaged >= 0))
    throw UsageError("--k3-damaged must be finite and >= 0 (got " + fmt(k3_damaged) + ")");
  finite_pos("--eps-stop", eps_stop);
  finite_pos("--eps-start", eps_start);
  if (!(eps_start > eps_stop)) throw UsageError("--eps-start must be > --eps-stop");
  finite_pos("--divergence-threshold", divergence_threshold);
  if (csv_stride < 1) throw UsageError("--csv-stride must be >= 1");
}

adastab::plants::OscillatorParameters<double> Settings::plant_parameters() const {
  adastab::plants::OscillatorParameters<double> p;
  p.k3 = k3;
  p.k3_damaged = k3_damaged;
  p.Ts = Ts;
  p.T_end = T_end;
  p.reset_state_at_damage = reset_state;
  return p;
}

nlohmann::json Settings::to_json() const {
  nlohmann::json j = {{"h", h},           {"N", measurements},       {"dt", dt()},
          {"sample_time", sample_time()}, {"Ts", Ts},    {"T_end", T_end},
          {"k3", k3},         {"k3_damaged", k3_damaged}, {"eps_stop", eps_stop},
          {"eps_start", eps_start}, {"restart", held_restart ? "held" : "initial"},
          {"reset_state", reset_state}, {"divergence_threshold", divergence_threshold}};
  j["faults"] = fault_specs;
  return j;
}

double relative_error(const RowVec& K, const Mat& Kref) {
  return (K - Kref.row(0)).norm() / Kref.norm();
}

double spectral_abscissa(const Mat& A) {
  return Eigen::EigenSolver<Mat>(A, false).eigenvalues().real().maxCoeff();
}

RunResult run(const std::string& controller, const Settings& s) {
  namespace sim = adastab::simulate;
  using adastab::PolicyIteration;
  s.validate();
  const adastab::plants::DamagedOscillators<double> plant_model(s.plant_parameters());
  const Mat K_nominal = plant_model.lqr_gain(s.k3);
  const Mat K_damaged = plant_model.lqr_gain(s.k3_damaged);

  sim::LinearPlant<double> plant(plant_model.A_before(), plant_model.B());
  plant.set_state(plant_model.x0());

  std::unique_ptr<adastab::AdaptiveController<double>> ctrl;
  PolicyIteration<double>* pi = nullptr;
  if (controller == "policy_iteration") {
    auto o = plant_model.policy_iteration_options();
    o.measurement_spacing = s.dt();
    o.measurements = s.measurements;
    o.eps_stop = s.eps_stop;
    o.eps_start = s.eps_start;
    o.restart = s.held_restart ? adastab::PolicyRestart::HeldPolicy : adastab::PolicyRestart::InitialPolicy;
    auto p = std::make_unique<PolicyIteration<double>>(plant_model.B(), plant_model.Q(), plant_model.R(),
                                                       plant_model.K0(), o);
    pi = p.get();
    ctrl = std::move(p);
  } else if (controller == "lqr") {
    ctrl = std::make_unique<sim::FunctionController<double>>(
        sim::FunctionController<double>::state_feedback(K_nominal, "lqr"));
  } else {
    throw UsageError("unknown controller '" + controller + "'");
  }

  sim::LoopOptions<double> lo;
  lo.faults = s.faults;
  lo.sample_time = s.sample_time();
  lo.end_time = s.T_end;
  lo.Q = plant_model.Q();
  lo.R = plant_model.R();
  lo.divergence_threshold = s.divergence_threshold;
  lo.progress_label = "damaged_oscillators/" + controller;
  sim::SampledDataLoop<double> loop(plant, *ctrl, lo);
  sim::Event<double> damage;
  damage.time = s.Ts;
  damage.label = "stiffness loss";
  const Mat A_after = plant_model.A_after();
  damage.change = [A_after](sim::Plant<double>& p) { static_cast<sim::LinearPlant<double>&>(p).set_A(A_after); };
  if (s.reset_state) damage.reset_state = plant_model.x0();
  loop.add_event(damage);

  RunResult r;
  r.controller = controller;
  r.Ts = s.Ts;
  const Eigen::Index rows = loop.steps() + 1;
  r.gain_history = Mat::Zero(rows, 4);
  r.stiffness = Vec::Zero(rows);
  long long last_updates = 0, last_detections = 0, last_intervals = 0;
  RowVec K_prev = plant_model.K0().row(0);
  const double Ts = s.Ts;
  loop.set_observer([&](Eigen::Index k, double t, const Vec&, const Vec&) {
    RowVec K = pi ? RowVec(pi->gain().row(0)) : RowVec(K_nominal.row(0));
    r.gain_history.row(k) = K;
    r.stiffness(k) = plant_model.stiffness_at(t);
    if (!pi) return;
    const auto& st = pi->status();
    if (st.intervals == last_intervals) return;
    last_intervals = st.intervals;
    const bool new_gain = st.policy_updates != last_updates || (K - K_prev).norm() > 0;
    const bool detected = st.change_detections != last_detections;
    if (detected && t >= Ts - 1e-12 && !std::isfinite(r.detection_at_s)) r.detection_at_s = t;
    if (st.last_outcome == adastab::IntervalOutcome::Converged) {
      if (t < Ts && !std::isfinite(r.converged_before_s)) r.converged_before_s = t;
      if (t >= Ts && !std::isfinite(r.converged_after_s)) r.converged_after_s = t;
    }
    if (new_gain || detected) {
      GainEvent e;
      e.t = t;
      e.outcome = adastab::to_string(st.last_outcome);
      e.K = K;
      e.error_nominal = relative_error(K, K_nominal);
      e.error_damaged = relative_error(K, K_damaged);
      r.events.push_back(e);
    }
    last_updates = st.policy_updates;
    last_detections = st.change_detections;
    K_prev = K;
  });

  r.sim = loop.run();
  const auto& rec = r.sim.record;
  const Eigen::Index n_rows = rec.size();
  // The last row has no update: repeat the gain of the last interval.
  if (n_rows >= 2) {
    r.gain_history.row(n_rows - 1) = r.gain_history.row(n_rows - 2);
    r.stiffness(n_rows - 1) = plant_model.stiffness_at(rec.time()(n_rows - 1));
  }
  r.gain_history.conservativeResize(n_rows, 4);
  r.stiffness.conservativeResize(n_rows);

  const bool reached_damage = !r.sim.events.empty() && r.sim.stop_time >= Ts;
  const double t_stop = r.sim.stop_time;
  if (reached_damage) {
    r.J_before = sim::cost_between(r.sim, 0.0, Ts).J;
    r.J_after = sim::cost_between(r.sim, Ts, t_stop).J;
  } else {
    r.J_before = sim::total_cost(r.sim).J;
  }
  // Gain in force just before Ts and at the end.
  Eigen::Index k_ts = 0;
  while (k_ts + 1 < n_rows && rec.time()(k_ts + 1) < Ts) ++k_ts;
  r.gain_at_damage = r.gain_history.row(k_ts);
  r.final_gain = r.gain_history.row(n_rows - 1);
  r.error_nominal_at_damage = relative_error(r.gain_at_damage, K_nominal);
  r.error_damaged_final = relative_error(r.final_gain, K_damaged);
  r.abscissa_after = spectral_abscissa(plant_model.A_after() - plant_model.B() * r.final_gain);
  r.final_state_norm = rec.states().row(n_rows - 1).norm();
  {
    double mx = 0;
    for (Eigen::Index k = 0; k < n_rows; ++k)
      if (rec.time()(k) >= t_stop - 5.0) mx = std::max(mx, rec.states().row(k).norm());
    r.growth_after = mx / plant_model.x0().norm();
  }
  if (pi) {
    r.policy_updates = pi->status().policy_updates;
    r.change_detections = pi->status().change_detections;
    r.rejected_intervals = pi->status().rejected_intervals;
  } else {
    const auto c = plant_model.fixed_gain_costs(K_nominal);
    r.J_before_continuous = c.before;
    r.J_after_continuous = c.after;
  }
  if (!r.sim.completed()) {
    r.status = std::string(adastab::simulate::to_string(r.sim.status)) + ": " + r.sim.message;
  }
  if (r.abscissa_after > 0 && reached_damage) {
    std::ostringstream os;
    os << "closed loop unstable after the damage (max Re eig(A(k3') - B K) = " << std::setprecision(4)
       << r.abscissa_after << " 1/s; ||x|| over the last 5 s up to " << std::setprecision(3) << r.growth_after
       << " x ||x0||): physics, not a failure";
    r.note = os.str();
  }
  return r;
}

Run to_run(const RunResult& r) {
  Run out;
  out.scenario = r.scenario;
  out.controller = r.controller;
  out.status = r.status;
  out.fallback_rates = fallback_rates(r.sim.diagnostics.fallback_shares());
  add_fault_metrics(out.metrics, r.sim);
  auto& m = out.metrics;
  m["J_before"] = r.J_before;
  m["J_after"] = r.J_after;
  m["detection_time_s"] = r.detection_time_s();
  m["update_time_mean_us"] = r.sim.update_time_mean_us;
  m["update_time_max_us"] = r.sim.update_time_max_us;
  m["gain_error_damaged"] = r.error_damaged_final;
  m["gain_error_nominal_at_Ts"] = r.error_nominal_at_damage;
  m["closed_loop_abscissa_after"] = r.abscissa_after;
  m["final_state_norm"] = r.final_state_norm;
  m["stop_time_s"] = r.sim.stop_time;
  if (r.controller == "policy_iteration") {
    m["policy_updates"] = static_cast<double>(r.policy_updates);
    m["change_detections"] = static_cast<double>(r.change_detections);
    m["converged_before_Ts_at_s"] = r.converged_before_s;
    m["converged_after_Ts_at_s"] = r.converged_after_s;
    m["detection_at_s"] = r.detection_at_s;
  } else {
    m["J_before_continuous_law"] = r.J_before_continuous;
    m["J_after_continuous_law"] = r.J_after_continuous;
  }
  for (int j = 0; j < r.final_gain.size(); ++j) m["K_final_" + std::to_string(j + 1)] = r.final_gain(j);
  return out;
}

void write_csv(const std::string& path, const RunResult& r, int stride) {
  AtomicOutputFile out(path);
  std::ostream& f = out.stream();
  const auto& rec = r.sim.record;
  f << "t,q1,q2,v1,v2,u,k3,J,J_x,E_u,K1,K2,K3,K4,fallback";
  write_diagnostics_header(f, r.sim);
  f << '\n';
  f << std::setprecision(10);
  for (Eigen::Index k = 0; k < rec.size(); ++k) {
    if (k % stride != 0 && k + 1 != rec.size()) continue;
    const double Jx = rec.state_cost()(k), Eu = rec.input_cost()(k);
    f << rec.time()(k);
    for (int i = 0; i < 4; ++i) f << ',' << rec.states()(k, i);
    f << ',' << rec.inputs()(k, 0) << ',' << r.stiffness(k) << ',' << Jx + Eu << ',' << Jx << ',' << Eu;
    for (int i = 0; i < 4; ++i) f << ',' << r.gain_history(k, i);
    f << ',' << rec.fallback()(k);
    write_diagnostics_row(f, r.sim, k);
    f << '\n';
  }
  out.commit();
}

void write_gains_csv(const std::string& path, const RunResult& r) {
  AtomicOutputFile out(path);
  std::ostream& f = out.stream();
  f << "t,outcome,K1,K2,K3,K4,error_vs_lqr_k3,error_vs_lqr_k3_damaged\n" << std::setprecision(10);
  for (const auto& e : r.events) {
    f << e.t << ',' << e.outcome;
    for (int i = 0; i < e.K.size(); ++i) f << ',' << e.K(i);
    f << ',' << e.error_nominal << ',' << e.error_damaged << '\n';
  }
  out.commit();
}

std::string gain_string(const RowVec& K) {
  std::ostringstream os;
  os << "[";
  for (int i = 0; i < K.size(); ++i) os << (i ? " " : "") << std::setw(9) << std::fixed << std::setprecision(5) << K(i);
  os << "]";
  return os.str();
}

void print_report(std::ostream& os, const std::vector<RunResult>& runs, const Settings& s) {
  const auto th = adastab::plants::oscillator_thesis_results();
  const adastab::plants::DamagedOscillators<double> pm(s.plant_parameters());
  os << "Damaged oscillators (thesis Sec. 5.4): k3 = " << s.k3 << " -> " << s.k3_damaged << " N/m at Ts = " << s.Ts
     << " s, " << (s.reset_state ? "state reset to x0 at Ts" : "no state reset") << ", T_end = " << s.T_end
     << " s\n";
  os << "  policy iteration: N = " << s.measurements << ", dt = " << s.dt() << " s, h = N dt = " << s.h
     << " s, K0 = [0 0 0 4] (u = -K x; thesis [0 0 0 -4] in u = K x), eps_stop = " << s.eps_stop
     << ", eps_start = " << s.eps_start << " (relative, docs/interpretations.md#excitation-guard)\n";
  os << "  controllers sampled every " << s.sample_time() << " s (zero-order hold); costs J = int x'x + u^2 dt"
     << " (Eq. 5.100), exact integrals of the simulated trajectory\n\n";
  const RunResult* pi = nullptr;
  const RunResult* lqr = nullptr;
  for (const auto& r : runs) {
    if (r.controller == "policy_iteration") pi = &r;
    if (r.controller == "lqr") lqr = &r;
  }
  Table t({"controller", "J_before", "J_after", "thesis J_after", "ratio", "detected [s after Ts]",
           "||K_end - K*(k3')||/||K*||", "status"});
  const bool cmp = s.thesis_scenario();
  for (const auto& r : runs) {
    const bool isp = r.controller == "policy_iteration";
    const std::optional<double> thesis =
        cmp ? std::optional<double>(isp ? th.J_after_adaptive : th.J_after_lqr) : std::nullopt;
    t.add({r.controller, fmt(r.J_before), fmt(r.J_after), fmt(thesis), ratio(r.J_after, thesis),
           isp ? fmt(r.detection_time_s(), 3)
               : std::string("-"),
           fmt(r.error_damaged_final, 3), r.status == "ok" ? (r.note.empty() ? "ok" : "ok, unstable") : "stopped"});
  }
  t.print(os);
  if (!cmp) os << "  (thesis figures omitted: Ts, T_end, k3, k3' or the reset differ from Table 5.15)\n";
  if (lqr && std::isfinite(lqr->J_after_continuous))
    os << "  lqr with the continuous law u(t) = -K x(t) (exact, plant header): J_before = "
       << fmt(lqr->J_before_continuous, 6) << ", J_after = " << fmt(lqr->J_after_continuous, 6)
       << (cmp ? " (thesis 0.6679)" : "") << "\n";
  if (pi && lqr && std::isfinite(pi->J_after) && std::isfinite(lqr->J_after)) {
    const double imp = 100.0 * (1.0 - pi->J_after / lqr->J_after);
    os << "  post-damage cost cut by policy iteration vs lqr: " << std::fixed << std::setprecision(2) << imp << " %";
    if (cmp) os << " (thesis " << th.improvement_percent << " %)";
    os << "\n" << std::defaultfloat;
  }
  for (const auto& r : runs) {
    if (!r.note.empty()) os << "  " << r.controller << ": " << r.note << "\n";
    if (r.status != "ok") os << "  " << r.controller << ": stopped early (" << r.status << "); partial results kept\n";
  }
  os << "  thesis: detection " << th.detection << "; LQR after the damage " << th.lqr_after_damage << "; J_before "
     << th.J_before << "\n";
  if (pi) {
    os << "\nPolicy iteration: sequence of gains (u = -K x)\n";
    Table g({"t [s]", "outcome", "K", "rel. dist. to K*(k3)", "rel. dist. to K*(k3')"});
    g.add({"0", "initial K0", gain_string(pm.K0().row(0)), fmt(relative_error(pm.K0().row(0), pm.lqr_gain(s.k3)), 3),
           fmt(relative_error(pm.K0().row(0), pm.lqr_gain(s.k3_damaged)), 3)});
    for (const auto& e : pi->events)
      g.add({fmt(e.t, 5), e.outcome, gain_string(e.K), fmt(e.error_nominal, 3), fmt(e.error_damaged, 3)});
    g.print(os);
    os << "  LQR gains (CARE): K*(k3 = " << s.k3 << ") = " << gain_string(pm.lqr_gain(s.k3).row(0))
       << ", K*(k3' = " << s.k3_damaged << ") = " << gain_string(pm.lqr_gain(s.k3_damaged).row(0)) << "\n";
    os << "  converged before Ts at t = " << fmt(pi->converged_before_s) << " s (gain error at Ts "
       << fmt(pi->error_nominal_at_damage, 3) << "); change detected at t = " << fmt(pi->detection_at_s)
       << " s; converged after Ts at t = " << fmt(pi->converged_after_s) << " s (final gain error "
       << fmt(pi->error_damaged_final, 3) << "); thesis: learning transient 1.65 s to ~8.5 s, back at"
       << " equilibrium ~15 s after Ts\n";
  }
}

}  // namespace oscillators
}  // namespace adastab_examples
