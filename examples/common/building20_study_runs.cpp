// examples/common/building20_study_runs.cpp -- the building study's runs
// (building20_study.hpp): one controller in the loop, the effort matching of
// Table 5.6 (SM stage, RM stage) and the runs of a scenario.
#include "building20_study.hpp"

#include "adastab/plants/building20.hpp"
#include "adastab/plants/building20_criteria.hpp"
#include "adastab/plants/building20_rm_plant.hpp"
#include "adastab/simulate/linear_plant.hpp"
#include "adastab/simulate/loop.hpp"
#include "adastab/tune/effort_matching.hpp"

namespace adastab_examples {
namespace building {

Simulation simulate_on(adastab::simulate::Plant<double>& plant, Controller& c, const Building& b,
                       const Settings& s, const adastab::io::SampledGroundMotion& xg, const std::string& label,
                       bool progress) {
  pl::Building20SensorOptions so;
  so.h = s.h;
  so.accelerometer_noise_std = s.noise;
  so.ground_noise_std = s.ground_noise;
  so.seed = s.seed;
  // --state exact: a state-feedback law on the SM plant gets x(t_k) and the
  // ground acceleration at t_k, no delay (the ideal information, a diagnostic).
  if (s.state == "exact" && c.measurement_size() == 0 && c.state_size() > 0) so.one_sample_delay = false;
  auto o = pl::building20_loop_options(b.sm, xg.duration(), so);
  o.faults = s.faults;
  o.divergence_threshold = s.divergence_threshold;
  o.show_progress = progress && s.show_progress;
  o.progress_label = label;
  plant.set_state(Vec::Zero(plant.state_size()));
  adastab::simulate::SampledDataLoop<double> loop(plant, c, o);
  loop.set_disturbance(xg.as_disturbance());
  // The identified AR coefficients after every update (one channel: the
  // ground acceleration), for the one-step prediction error below.
  const Eigen::Index rows = loop.steps() + 1, cap = c.diagnostics().ar_coefficients.size();
  const bool ar = c.disturbance_size() == 1 && cap > 0;
  Mat theta = Mat::Zero(ar ? rows : 0, cap);
  Eigen::VectorXi order = Eigen::VectorXi::Zero(ar ? rows : 0);
  if (ar) {
    loop.set_observer([&c, &theta, &order, rows](Eigen::Index k, double, const Vec&, const Vec&) {
      if (k >= rows) return;
      const auto& d = c.diagnostics();
      order(k) = d.ar_order;
      if (d.ar_order > 0) theta.row(k).head(d.ar_order) = d.ar_coefficients.head(d.ar_order).transpose();
    });
  }
  Simulation r;
  const auto t0 = std::chrono::steady_clock::now();
  r.sim = loop.run();
  r.wall_s = detail::seconds_since(t0);
  if (ar) {
    // e_{k+1} = d_{k+1} - sum_i theta_i(k) d_{k+1-i}: the model after the
    // update at t_k against the next sample the controller receives.
    const auto dm = r.sim.record.measured_disturbances();
    double se = 0, sd = 0;
    for (Eigen::Index k = 0; k + 1 < dm.rows() && k < rows; ++k) {
      const Eigen::Index n = order(k);
      if (n <= 0 || k + 1 < n) continue;
      double pred = 0;
      for (Eigen::Index i = 0; i < n; ++i) pred += theta(k, i) * dm(k - i, 0);
      const double e = dm(k + 1, 0) - pred;
      se += e * e;
      sd += dm(k + 1, 0) * dm(k + 1, 0);
    }
    if (sd > 0) r.prediction_error_relative = std::sqrt(se / sd);
  }
  if (!r.sim.completed()) r.status = std::string(adastab::simulate::to_string(r.sim.status)) + ": " + r.sim.message;
  if (r.sim.record.size() >= 2) {
    try {
      r.criteria = pl::building20_criteria(pl::building20_response(r.sim.record, pl::AccelerationKind::Absolute,
                                                                   b.sm.force_unit),
                                           b.criteria_data);
      r.has_criteria = true;
      r.peak_force_N = r.criteria.peak_actuator_force;
    } catch (const std::exception& e) {
      if (r.status == "ok") r.status = std::string("criteria failed: ") + e.what();
    }
  }
  return r;
}

void fill_metrics(RunResult& r, double steps) {
  auto& m = r.metrics;
  const auto& c = r.run.criteria;
  const bool ok = r.run.has_criteria;
  for (int i = 0; i < 8; ++i) m["J" + std::to_string(i + 1)] = ok ? c.J[std::size_t(i)] : detail::nan();
  m["J_x"] = ok ? c.J_x : detail::nan();
  m["effort"] = ok ? c.effort : detail::nan();
  m["peak_actuator_force_N"] = ok ? c.peak_actuator_force : detail::nan();
  m["actuator_capacity_N"] = ok ? c.actuator_capacity : detail::nan();
  m["update_time_mean_us"] = r.run.sim.update_time_mean_us;
  m["update_time_max_us"] = r.run.sim.update_time_max_us;
  m["run_wall_time_s"] = r.run.wall_s;
  m["design_time_s"] = r.run.design_s;
  // The plant's share of the loop: wall time minus the controller updates.
  const double upd = r.run.sim.update_time_mean_us * 1e-6 * double(r.run.sim.controller_updates);
  m["plant_step_mean_us"] = steps > 0 ? std::max(0.0, r.run.wall_s - upd) / steps * 1e6 : detail::nan();
  m["wall_time_s"] = r.wall_time_s;
  m["t_end_s"] = r.run.sim.stop_time;
  m["ar_prediction_error_relative"] = r.run.prediction_error_relative;
  {
    // The identified order and shift over the run (AR controllers; NaN otherwise).
    const auto& d = r.run.sim.diagnostics;
    double n_sum = 0, a_min = detail::nan(), rho_max = detail::nan();
    long cnt = 0;
    for (Eigen::Index k = 0; k < d.size(); ++k) {
      if (d.ar_order()(k) <= 0) continue;
      ++cnt;
      n_sum += d.ar_order()(k);
      a_min = std::isnan(a_min) ? d.alpha()(k) : std::min(a_min, d.alpha()(k));
      rho_max = std::isnan(rho_max) ? d.disturbance_model_radius()(k) : std::max(rho_max, d.disturbance_model_radius()(k));
    }
    m["ar_order_mean"] = cnt ? n_sum / double(cnt) : detail::nan();
    m["alpha_min"] = a_min;
    m["rho_z_max"] = rho_max;
  }
  if (r.match) {
    m["rho"] = r.match->rho;
    m["rho_thesis"] = r.match->rho_thesis;
    m["rho_sm"] = r.match->rho_sm;
    m["effort_target"] = r.match->target;
    m["effort_ratio"] = ok && r.match->target > 0 ? c.effort / r.match->target : detail::nan();
    m["effort_match_evaluations_sm"] = r.match->sm_evaluations;
    m["effort_match_evaluations_rm"] = r.match->rm_evaluations;
    m["effort_match_converged"] = r.match->converged ? 1.0 : 0.0;
    m["effort_match_time_s"] = r.match->time_s;
  }
}

Simulation rm_run(const std::string& controller, const Building& b, const Settings& s,
                  const adastab::io::SampledGroundMotion& xg, const std::string& label, double rho) {
  const auto t0 = std::chrono::steady_clock::now();
  auto c = make_controller(controller, b, s, rho);
  const double design = detail::seconds_since(t0);
  if (s.plant == "sm") {  // the diagnostic without model mismatch
    auto plant = b.sm.linear_plant();
    Simulation r = simulate_on(plant, *c, b, s, xg, label, true);
    r.design_s = design;
    return r;
  }
  auto plant = b.make_rm_plant(s);
  Simulation r = simulate_on(plant, *c, b, s, xg, label, true);
  r.design_s = design;
  return r;
}

double sm_effort(const std::string& controller, const Building& b, const Settings& s,
                 const adastab::io::SampledGroundMotion& xg, double rho) {
  auto c = make_controller(controller, b, s, rho);
  auto plant = b.sm.linear_plant();
  const Simulation r = simulate_on(plant, *c, b, s, xg, "effort match (SM)", false);
  if (!r.has_criteria || r.status != "ok") return std::numeric_limits<double>::infinity();
  return r.criteria.effort;
}

RunResult matched_run(const std::string& scenario, const std::string& controller, const Building& b,
                      const Settings& s, const adastab::io::SampledGroundMotion& xg, double target,
                      double rho_start) {
  const auto t0 = std::chrono::steady_clock::now();
  RunResult out;
  out.scenario = scenario;
  out.controller = controller;
  EffortMatch em;
  em.mode = s.effort_match;
  em.target = target;
  em.rho_thesis = thesis_rho(scenario, controller);
  em.rho_sm = em.rho = em.rho_thesis;
  const std::string label = "building20 " + scenario + " " + controller;
  if (s.effort_match == "thesis" || !(std::isfinite(target) && target > 0)) {
    if (s.effort_match != "thesis") em.note = "no finite adaptive effort to match: Table 5.6 R used";
    out.run = rm_run(controller, b, s, xg, label, em.rho);
    em.rm_evaluations = 1;
    em.converged = s.effort_match == "thesis";
  } else {
    // Stage 1: the SM as the plant (exact ZOH steps, milliseconds per run).
    adastab::tune::EffortMatchingOptions<double> o1;
    o1.rho_initial = rho_start > 0 ? rho_start : em.rho_thesis;
    o1.bracket_factor = rho_start > 0 ? 1.5 : 4;
    // Matched tighter than the RM stage needs: the RM refines from here.
    o1.relative_tolerance = s.effort_match == "sm" ? s.match_tolerance : 0.25 * s.match_tolerance;
    o1.max_iterations = 40;
    try {
      const auto m1 = adastab::tune::match_effort([&](double rho) { return sm_effort(controller, b, s, xg, rho); },
                                                  target, o1);
      em.rho_sm = m1.rho;
      em.effort_sm = m1.effort;
      em.sm_evaluations = m1.evaluations;
      em.converged = m1.converged;
      if (!m1.converged) em.note = "SM stage did not converge (best point used)";
    } catch (const std::exception& e) {
      em.note = std::string("SM stage failed (Table 5.6 R used): ") + e.what();
      em.rho_sm = em.rho_thesis;
    }
    em.rho = em.rho_sm;
    if (s.effort_match == "sm") {
      out.run = rm_run(controller, b, s, xg, label, em.rho);
      em.rm_evaluations = 1;
    } else {
      // Stage 2: the RM, from the SM's rho with a narrow bracket; the runs are
      // kept so that the best one is the reported run (no repeat).
      std::vector<std::pair<double, Simulation>> runs;
      auto eff = [&](double rho) {
        runs.emplace_back(rho, rm_run(controller, b, s, xg, label + " (match)", rho));
        const Simulation& r = runs.back().second;
        return r.has_criteria && r.status == "ok" ? r.criteria.effort : std::numeric_limits<double>::infinity();
      };
      adastab::tune::EffortMatchingOptions<double> o2;
      o2.rho_initial = em.rho_sm;
      o2.bracket_factor = 1.25;
      o2.relative_tolerance = s.match_tolerance;
      o2.max_iterations = 12;
      o2.max_bracket_expansions = 20;
      try {
        const auto m2 = adastab::tune::match_effort(eff, target, o2);
        em.rho = m2.rho;
        em.converged = m2.converged;
        if (!m2.converged) em.note += (em.note.empty() ? "" : "; ") + std::string("RM stage did not converge");
      } catch (const std::exception& e) {
        em.converged = false;
        em.note += (em.note.empty() ? "" : "; ") + std::string("RM stage failed: ") + e.what();
        // best finite run so far
        double best = std::numeric_limits<double>::infinity();
        for (const auto& [rho, r] : runs)
          if (r.has_criteria && std::abs(r.criteria.effort - target) < best) {
            best = std::abs(r.criteria.effort - target);
            em.rho = rho;
          }
      }
      em.rm_evaluations = int(runs.size());
      auto it = std::find_if(runs.begin(), runs.end(), [&](const auto& pr) { return pr.first == em.rho; });
      if (it == runs.end()) {
        out.run = rm_run(controller, b, s, xg, label, em.rho);
        ++em.rm_evaluations;
      } else {
        out.run = std::move(it->second);
      }
    }
  }
  em.time_s = detail::seconds_since(t0);
  out.match = em;
  out.status = out.run.status;
  out.wall_time_s = em.time_s;
  return out;
}

std::vector<RunResult> run_scenario(const std::string& scenario, const std::vector<std::string>& controllers,
                                    const Building& b, const Settings& s) {
  const auto xg = excitation(scenario, b, s);
  const double steps = std::ceil(xg.duration() / s.h - 1e-9);
  std::vector<RunResult> out;
  auto selected = [&](const char* c) {
    return std::find(controllers.begin(), controllers.end(), c) != controllers.end();
  };
  const bool need_reference = selected("ar_lqr_infinite") || selected("lqg") || selected("hinf");
  double target = detail::nan();
  auto plain = [&](const std::string& c) {
    RunResult r;
    r.scenario = scenario;
    r.controller = c;
    const auto t0 = std::chrono::steady_clock::now();
    r.run = rm_run(c, b, s, xg, "building20 " + scenario + " " + c, 0);
    r.wall_time_s = detail::seconds_since(t0);
    r.status = r.run.status;
    fill_metrics(r, steps);
    return r;
  };
  if (need_reference) {
    out.push_back(plain("ar_lqr_infinite"));
    if (out.back().run.has_criteria) target = out.back().run.criteria.effort;
  }
  double rho_lqg = 0;
  for (const auto& c : controllers) {
    if (c == "ar_lqr_infinite") continue;
    if (effort_matched(c)) {
      // Each H-infinity synthesis of the 60-state problem costs seconds, so
      // its search starts near the answer: 3 x the LQG's matched rho (the
      // ratio measured on this study, 2.6-3.0; Table 5.6's is ~48 for its
      // own model), else Table 5.6's value.
      const double start = c == "hinf" && rho_lqg > 0 ? 3.0 * rho_lqg : 0.0;
      RunResult r = matched_run(scenario, c, b, s, xg, target, start);
      if (c == "lqg" && r.match && r.match->converged) rho_lqg = r.match->rho;
      fill_metrics(r, steps);
      out.push_back(std::move(r));
    } else {
      out.push_back(plain(c));
    }
  }
  return out;
}

Run to_run(const RunResult& r) {
  Run out;
  out.scenario = r.scenario;
  out.controller = r.controller;
  out.metrics = r.metrics;
  out.status = r.status;
  out.fallback_rates = fallback_rates(r.run.sim.diagnostics.fallback_shares());
  add_fault_metrics(out.metrics, r.run.sim);
  return out;
}

}  // namespace building
}  // namespace adastab_examples
