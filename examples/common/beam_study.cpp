// examples/common/beam_study.cpp -- the beam-under-a-moving-load study of
// thesis Sec. 5.3 (beam_study.hpp has the plant, the scenarios and the five
// controllers): the CVODE plant, the controllers, the open-loop optimum, the
// report and the CSV files.
#include "beam_study.hpp"

#include "adastab/baseline/clipped_lqr.hpp"
#include "adastab/baseline/open_loop_optimal.hpp"
#include "adastab/baseline/passive.hpp"
#include "adastab/baseline/skyhook.hpp"
#include "adastab/control/lyapunov_switching.hpp"
#include "adastab/plants/beam_moving_load.hpp"
#include "adastab/simulate/loop.hpp"
#include "adastab/simulate/metrics.hpp"
#include "adastab/simulate/nonlinear_plant.hpp"

namespace adastab_examples {
namespace beam {

const std::vector<std::string>& scenario_names() {
  static const std::vector<std::string> v{"accelerating", "constant_speed", "decelerating_stop", "stop_and_go"};
  return v;
}

const std::vector<std::string>& controller_names() {
  static const std::vector<std::string> v{"passive", "lyapunov_switching", "open_loop_optimal", "clipped_lqr",
                                          "skyhook"};
  return v;
}

void Settings::validate() const {
  auto pos = [](const char* opt, double v) {
    if (!(std::isfinite(v) && v > 0)) throw UsageError(std::string(opt) + " must be finite and > 0 (got " + fmt(v) + ")");
  };
  pos("--h", h);
  pos("--alpha", alpha_margin);
  if (!(std::isfinite(u0) && u0 >= -1 && u0 <= 1)) throw UsageError("--u0 must lie in [-1, 1] (got " + fmt(u0) + ")");
  if (modes < 1 || modes > 200) throw UsageError("--modes must be in [1, 200] (got " + std::to_string(modes) + ")");
  if (layout != "staggered" && layout != "equidistant" && layout != "table_literal")
    throw UsageError("--layout must be staggered, equidistant or table_literal (got '" + layout + "')");
  if (!(std::isfinite(zeta) && zeta >= 0)) throw UsageError("--zeta must be finite and >= 0 (got " + fmt(zeta) + ")");
  if (!(std::isfinite(horizon) && horizon >= 0))
    throw UsageError("--horizon must be finite and >= 0 (0: Table 5.13; got " + fmt(horizon) + ")");
  pos("--ol-h", ol_h);
  if (ol_substeps < 1) throw UsageError("--ol-substeps must be >= 1");
  if (ol_max_evaluations < 1) throw UsageError("--ol-max-evals must be >= 1");
  if (!(std::isfinite(ol_max_seconds) && ol_max_seconds >= 0)) throw UsageError("--ol-max-seconds must be >= 0");
  if (ol_multistart < 0) throw UsageError("--ol-multistart must be >= 0");
  if (ol_starts != "all" && ol_starts != "cheapest")
    throw UsageError("--ol-starts must be all or cheapest (got '" + ol_starts + "')");
  pos("--clipped-r", clipped_r);
  pos("--rtol", rtol);
  pos("--atol", atol);
  if (csv_stride < 1) throw UsageError("--csv-stride must be >= 1");
}

adastab::plants::BeamParameters<double> Settings::beam_parameters() const {
  adastab::plants::BeamParameters<double> p;
  p.modes = modes;
  p.support_fractions = adastab::plants::support_fractions<double>(adastab::plants::support_layout_from_string(layout));
  p.structural_damping_ratio = zeta;
  return p;
}

nlohmann::json Settings::to_json() const {
  nlohmann::json j = {{"h", h},           {"alpha_margin", alpha_margin}, {"u0", u0},
          {"modes", modes},   {"layout", layout},             {"zeta", zeta},
          {"horizon_override", horizon}, {"ol_h", ol_h},      {"ol_substeps", ol_substeps},
          {"ol_max_evaluations", ol_max_evaluations},         {"ol_max_seconds", ol_max_seconds},
          {"ol_multistart", ol_multistart},                   {"ol_starts", ol_starts},                   {"clipped_r", clipped_r},
          {"rtol", rtol},     {"atol", atol}};
  j["faults"] = fault_specs;
  return j;
}

Scenario make_scenario(const std::string& name, const Settings& s) {
  const auto bp = s.beam_parameters();
  BeamMovingLoad<double> beam(bp);
  auto motion = LoadMotion<double>::thesis(adastab::plants::beam_scenario_from_string(name), bp.L);
  const double T = s.horizon > 0 ? s.horizon : motion.horizon();
  return Scenario{name, std::move(beam), std::move(motion), T};
}

namespace detail {

/// x' = (A + sum u_j B_j) x + F(s(t)) as a CVODE plant with its Jacobian.
std::unique_ptr<adastab::simulate::NonlinearPlant<double>> make_plant(const Scenario& sc, const Settings& s) {
  namespace sim = adastab::simulate;
  const auto bp = sc.beam.bilinear_plant();
  const Eigen::Index n = sc.beam.modes(), nx = 2 * n, m = sc.beam.supports();
  struct Data {
    Mat A;
    std::vector<Mat> B;
    Vec tmp;
    LoadMotion<double> motion;
    double P_over_mu, L;
    Eigen::Index n;
  };
  auto d = std::make_shared<Data>(Data{bp.A, bp.B, Vec::Zero(nx), sc.motion, sc.beam.parameters().P / sc.beam.parameters().mu,
                                       sc.beam.parameters().L, n});
  auto f = [d, m](double t, const Eigen::Ref<const Vec>& x, const Eigen::Ref<const Vec>& u,
                  const Eigen::Ref<const Vec>&, Eigen::Ref<Vec> dx) {
    dx.noalias() = d->A * x;
    for (Eigen::Index j = 0; j < m; ++j) {
      d->tmp.noalias() = d->B[static_cast<std::size_t>(j)] * x;
      dx += u(j) * d->tmp;
    }
    const double sp = d->motion.position(std::max(0.0, t));
    if (sp >= 0 && sp < d->L) {
      const double pi = EIGEN_PI;
      for (Eigen::Index l = 1; l <= d->n; ++l) dx(d->n + l - 1) -= d->P_over_mu * std::sin(l * pi * sp / d->L);
    }
  };
  sim::CvodeOptions co;
  co.relative_tolerance = s.rtol;
  co.absolute_tolerance = s.atol;
  auto plant = std::make_unique<sim::NonlinearPlant<double>>(nx, m, 0, f, co);
  plant->set_jacobian([d, m](double, const Eigen::Ref<const Vec>&, const Eigen::Ref<const Vec>& u,
                             const Eigen::Ref<const Vec>&, Eigen::Ref<Mat> J) {
    J = d->A;
    for (Eigen::Index j = 0; j < m; ++j) J += u(j) * d->B[static_cast<std::size_t>(j)];
  });
  plant->set_cost_absolute_tolerance(std::max(1e-14, s.atol * 1e-2));
  plant->set_state(Vec::Zero(nx));
  return plant;
}

std::vector<std::string> state_names(Eigen::Index n) {
  std::vector<std::string> v;
  for (Eigen::Index l = 1; l <= n; ++l) v.push_back("V" + std::to_string(l));
  for (Eigen::Index l = 1; l <= n; ++l) v.push_back("dV" + std::to_string(l));
  return v;
}

}  // namespace detail

RunResult simulate_controller(const Scenario& sc, const Settings& s, adastab::AdaptiveController<double>& ctrl,
                              const std::string& name, double h) {
  namespace sim = adastab::simulate;
  auto plant = detail::make_plant(sc, s);
  sim::LoopOptions<double> lo;
  lo.faults = s.faults;
  lo.sample_time = h;
  lo.end_time = sc.T_f;
  lo.Q = sc.beam.Q();
  lo.R = Mat::Zero(sc.beam.supports(), sc.beam.supports());
  lo.progress_label = "beam/" + sc.name + "/" + name;
  sim::SampledDataLoop<double> loop(*plant, ctrl, lo);
  const LoadMotion<double> motion = sc.motion;
  if (ctrl.parameter_size() > 0)
    loop.set_parameter_sensor([motion](double t, const Eigen::Ref<const Vec>&, Eigen::Ref<Vec> g) {
      const auto st = motion.state(std::max(0.0, t));
      g(0) = st.position;
      g(1) = st.speed;
    });
  RunResult r;
  r.scenario = sc.name;
  r.controller = name;
  const auto t0 = std::chrono::steady_clock::now();
  r.sim = loop.run();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& rec = r.sim.record;
  r.load_position.resize(rec.size());
  r.load_speed.resize(rec.size());
  for (Eigen::Index k = 0; k < rec.size(); ++k) {
    const auto st = motion.state(std::max(0.0, rec.time()(k)));
    r.load_position(k) = st.position;
    r.load_speed(k) = st.speed;
  }
  r.J = sim::total_cost(r.sim).J;
  if (!r.sim.completed()) r.status = std::string(sim::to_string(r.sim.status)) + ": " + r.sim.message;
  return r;
}

std::unique_ptr<adastab::AdaptiveController<double>> make_lyapunov_switching(const Scenario& sc,
                                                                                     const Settings& s,
                                                                                     double alpha_margin,
                                                                                     double u0) {
  const auto bp = sc.beam.bilinear_plant();
  adastab::LyapunovSwitchingOptions<double> o;
  o.alpha_margin = alpha_margin;
  (void)s;
  const Vec u0v = Vec::Constant(sc.beam.supports(), u0);
  return std::make_unique<adastab::LyapunovSwitching<double>>(bp.A, bp.B, bp.B_z, bp.u_min, bp.u_max, bp.Q, u0v,
                                                              sc.beam.disturbance_model(), o);
}

std::unique_ptr<adastab::AdaptiveController<double>> make_controller(const std::string& name,
                                                                     const Scenario& sc, const Settings& s) {
  namespace bl = adastab::baseline;
  const auto bp = sc.beam.bilinear_plant();
  const auto& p = sc.beam.parameters();
  const Eigen::Index n = sc.beam.modes(), m = sc.beam.supports();
  if (name == "passive") return std::make_unique<bl::Passive<double>>(bp.A, bp.B, bp.B_z, bp.u_min, bp.u_max, bp.u_max);
  if (name == "lyapunov_switching") return make_lyapunov_switching(sc, s, s.alpha_margin, s.u0);
  const double u_zero_force = -(p.c_max + p.c_min) / (p.c_max - p.c_min);  // c_j(u) = 0 in Eq. (5.59)
  if (name == "clipped_lqr") {
    bl::ClippedLqrOptions<double> o;
    o.force_directions = Mat::Zero(2 * n, m);
    for (Eigen::Index j = 0; j < m; ++j)
      o.force_directions.col(j).tail(n) = -sc.beam.mode_shapes(sc.beam.support_position(j)) / p.mu;
    o.zero_force_control = Vec::Constant(m, u_zero_force);
    return std::make_unique<bl::ClippedLqr<double>>(bp.A, bp.B, bp.B_z, bp.u_min, bp.u_max, bp.Q,
                                                    s.clipped_r * Mat::Identity(m, m), o);
  }
  if (name == "skyhook") {
    Mat S_rel = Mat::Zero(m, 2 * n), S_abs = Mat::Zero(m, 2 * n);
    for (Eigen::Index j = 0; j < m; ++j) {
      const Vec g = sc.beam.mode_shapes(sc.beam.support_position(j));
      S_rel.row(j).tail(n) = (2.0 / p.L) * g.transpose();  // w_t(a_j)
      S_abs.row(j).head(n) = (2.0 / p.L) * g.transpose();  // w(a_j): displacement-velocity skyhook
    }
    bl::SkyhookOptions<double> o;
    o.zero_force_control = Vec::Constant(m, u_zero_force);
    return std::make_unique<bl::Skyhook<double>>(bp.A, bp.B, bp.B_z, bp.u_min, bp.u_max, S_abs, S_rel, o);
  }
  throw UsageError("unknown controller '" + name + "'");
}

RunResult run_controller(const std::string& name, const Scenario& sc, const Settings& s) {
  auto c = make_controller(name, sc, s);
  return simulate_controller(sc, s, *c, name, s.h);
}

Mat average_controls(const RunResult& r, Eigen::Index m, Eigen::Index N, double h_ol) {
  Mat U = Mat::Zero(m, N);
  Vec w = Vec::Zero(N);
  const auto& rec = r.sim.record;
  for (Eigen::Index k = 0; k + 1 < rec.size(); ++k) {
    const double t0 = rec.time()(k), t1 = rec.time()(k + 1);
    // split [t0, t1) over the grid intervals it overlaps
    double a = t0;
    while (a < t1 - 1e-12) {
      const Eigen::Index i = std::min<Eigen::Index>(N - 1, static_cast<Eigen::Index>(std::floor(a / h_ol + 1e-9)));
      const double b = std::min(t1, (i + 1) * h_ol);
      const double len = std::max(0.0, b - a);
      U.col(i) += len * rec.inputs().row(k).transpose();
      w(i) += len;
      if (b <= a) break;
      a = b;
    }
  }
  for (Eigen::Index i = 0; i < N; ++i) U.col(i) = w(i) > 0 ? Vec(U.col(i) / w(i)) : Vec::Zero(m);
  return U.cwiseMax(-1.0).cwiseMin(1.0);
}

RunResult run_open_loop_optimal(const Scenario& sc, const Settings& s,
                                const std::vector<const RunResult*>& warm_starts) {
  namespace bl = adastab::baseline;
  const auto t0 = std::chrono::steady_clock::now();
  const auto bp = sc.beam.bilinear_plant();
  const Eigen::Index m = sc.beam.supports(), nx = sc.beam.state_dim();
  const Eigen::Index N = std::max<Eigen::Index>(1, static_cast<Eigen::Index>(std::llround(sc.T_f / s.ol_h)));
  const double h_ol = sc.T_f / static_cast<double>(N);
  const int sub = s.ol_substeps;
  Mat Z(nx, N * sub + 1);
  for (Eigen::Index i = 0; i <= N * sub; ++i)
    Z.col(i) = sc.beam.load_forcing(sc.motion.position(std::min(sc.T_f, i * h_ol / sub)));
  auto pb = bl::make_open_loop_problem(bp, Vec::Zero(nx), h_ol, N, Z, bl::DisturbanceHold::FirstOrder, sub);
  bl::OpenLoopCost<double> cost(pb);
  struct Cand {
    std::string name;
    Mat U;
  };
  std::vector<Cand> cands{{"centre u = 0", Mat::Zero(m, N)}, {"passive u = 1", Mat::Ones(m, N)}};
  for (const RunResult* w : warm_starts) {
    if (!w || w->sim.record.size() <= 1) continue;
    Mat U = average_controls(*w, m, N, h_ol);
    // A start equal to one already listed (passive's averaged control is u = 1) is the same LBFGS run.
    const bool dup = std::any_of(cands.begin(), cands.end(), [&](const Cand& c) { return c.U == U; });
    if (!dup) cands.push_back({w->controller + " (averaged)", std::move(U)});
  }
  // The problem is bilinear, hence non-convex: LBFGS finds a local optimum
  // of the start it is given. Every candidate is a start (cheapest first)
  // unless ol_starts = "cheapest"; the lowest local optimum is the yardstick.
  std::vector<double> J0(cands.size());
  std::vector<std::size_t> order(cands.size());
  for (std::size_t i = 0; i < cands.size(); ++i) J0[i] = cost.cost(cands[i].U), order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return J0[a] < J0[b]; });
  if (s.ol_starts == "cheapest") order.resize(1);
  bl::OpenLoopOptions o;
  o.max_evaluations = s.ol_max_evaluations;
  o.max_seconds = s.ol_max_seconds;
  o.ftol_rel = 1e-10;
  std::optional<bl::OpenLoopResult<double>> res;
  std::size_t bi = order.front();
  int evaluations = 0;
  std::vector<OpenLoopInfo::Start> starts;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t i = order[k];
    o.multistart = k == 0 ? s.ol_multistart : 0;  // the random starts follow the cheapest candidate's
    if (adastab::simulate::stderr_is_terminal())  // minutes in all on stop_and_go: say where it is
      std::cerr << "\rbeam/" << sc.name << "/open_loop_optimal: start " << (k + 1) << " of " << order.size() << " ('"
                << cands[i].name << "')        " << std::flush;
    auto ri = bl::solve_open_loop_optimal(cost, o, cands[i].U);
    evaluations += ri.evaluations;
    starts.push_back({cands[i].name + (o.multistart > 0 ? " + " + std::to_string(o.multistart) + " random" : ""),
                      J0[i], ri.cost, ri.evaluations, ri.status_name});
    if (!res || ri.cost < res->cost) res = std::move(ri), bi = i;
  }
  if (adastab::simulate::stderr_is_terminal()) std::cerr << "\r" << std::string(78, ' ') << "\r" << std::flush;
  const double t_opt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double best = J0[bi];

  bl::OpenLoopOptimal<double> replay(res->u, h_ol, nx);
  RunResult r = simulate_controller(sc, s, replay, "open_loop_optimal", h_ol);
  r.seconds += t_opt;
  r.ol.h = h_ol;
  r.ol.N = N;
  r.ol.J_internal = res->cost;
  r.ol.J_start = best;
  r.ol.start = cands[bi].name;
  r.ol.starts = starts;
  r.ol.J_cheapest_start = starts.front().J_end;
  r.ol.evaluations = evaluations;
  r.ol.seconds = t_opt;
  r.ol.status = res->status_name;
  r.ol.converged = res->converged;
  r.ol.projected_gradient = res->projected_gradient_norm;
  r.ol.U = res->u;
  if (!res->converged)
    r.note = "optimiser stopped by " + res->status_name + " after " + std::to_string(res->evaluations) +
             " evaluations (|projected gradient| " + fmt(res->projected_gradient_norm, 3) +
             "): an upper bound of the optimum";
  return r;
}

std::vector<RunResult> run_scenario(const std::string& scenario, const std::vector<std::string>& controllers,
                                    const Settings& s) {
  const Scenario sc = make_scenario(scenario, s);
  std::vector<RunResult> out;
  bool want_ol = false;
  for (const auto& c : controllers) {
    if (c == "open_loop_optimal") {
      want_ol = true;
      continue;
    }
    out.push_back(run_controller(c, sc, s));
  }
  if (want_ol) {
    std::vector<const RunResult*> ws;
    for (const auto& r : out) ws.push_back(&r);
    RunResult ol = run_open_loop_optimal(sc, s, ws);
    // keep the order: insert at the position of open_loop_optimal
    std::vector<RunResult> ordered;
    std::size_t k = 0;
    for (const auto& c : controllers) {
      if (c == "open_loop_optimal")
        ordered.push_back(std::move(ol));
      else
        ordered.push_back(std::move(out[k++]));
    }
    out = std::move(ordered);
  }
  return out;
}

const RunResult* find(const std::vector<RunResult>& runs, const std::string& scenario, const std::string& c) {
  for (const auto& r : runs)
    if (r.scenario == scenario && r.controller == c) return &r;
  return nullptr;
}

double normalised(const std::vector<RunResult>& runs, const RunResult& r) {
  const RunResult* ol = find(runs, r.scenario, "open_loop_optimal");
  return ol && std::isfinite(ol->J) && ol->J > 0 ? r.J / ol->J : std::numeric_limits<double>::quiet_NaN();
}

Run to_run(const std::vector<RunResult>& runs, const RunResult& r) {
  Run out;
  out.scenario = r.scenario;
  out.controller = r.controller;
  out.status = r.status;
  out.fallback_rates = fallback_rates(r.sim.diagnostics.fallback_shares());
  add_fault_metrics(out.metrics, r.sim);
  auto& m = out.metrics;
  m["J"] = r.J;
  m["J_normalised"] = normalised(runs, r);
  m["update_time_mean_us"] = r.sim.update_time_mean_us;
  m["update_time_max_us"] = r.sim.update_time_max_us;
  m["wall_time_s"] = r.seconds;
  m["T_f"] = r.sim.stop_time;
  if (r.controller == "open_loop_optimal") {
    m["ol_J_internal"] = r.ol.J_internal;
    m["ol_h"] = r.ol.h;
    m["ol_intervals"] = static_cast<double>(r.ol.N);
    m["ol_evaluations"] = r.ol.evaluations;
    m["ol_solve_time_s"] = r.ol.seconds;
    m["ol_converged"] = r.ol.converged ? 1 : 0;
    m["ol_projected_gradient"] = r.ol.projected_gradient;
    m["ol_starts"] = static_cast<double>(r.ol.starts.size());
    m["ol_J_cheapest_start"] = r.ol.J_cheapest_start;
    // How much the other starts lowered the yardstick (0: the cheapest candidate's optimum was the best).
    m["ol_improvement_over_cheapest_start"] = 1.0 - r.ol.J_internal / r.ol.J_cheapest_start;
  }
  return out;
}

void write_csv(const std::string& path, const Scenario& sc, const RunResult& r, int stride) {
  AtomicOutputFile out(path);
  std::ostream& f = out.stream();
  const auto& rec = r.sim.record;
  const Eigen::Index n = sc.beam.modes(), m = sc.beam.supports();
  f << "t,s,v";
  for (const auto& nm : detail::state_names(n)) f << ',' << nm;
  for (Eigen::Index j = 1; j <= m; ++j) f << ",u" << j;
  f << ",J,w_mid,w_load";
  write_diagnostics_header(f, r.sim);
  f << "\n" << std::setprecision(10);
  const double L = sc.beam.parameters().L;
  for (Eigen::Index k = 0; k < rec.size(); ++k) {
    if (k % stride != 0 && k + 1 != rec.size()) continue;
    const Vec x = rec.states().row(k).transpose();
    f << rec.time()(k) << ',' << r.load_position(k) << ',' << r.load_speed(k);
    for (Eigen::Index i = 0; i < 2 * n; ++i) f << ',' << x(i);
    for (Eigen::Index j = 0; j < m; ++j) f << ',' << rec.inputs()(k, j);
    const double sp = std::min(r.load_position(k), L);
    f << ',' << rec.state_cost()(k) << ',' << sc.beam.deflection(x, L / 2) << ',' << sc.beam.deflection(x, sp);
    write_diagnostics_row(f, r.sim, k);
    f << '\n';
  }
  out.commit();
}

void print_table_5_14(std::ostream& os, const std::vector<RunResult>& runs, const std::vector<std::string>& scen,
                      const Settings& s) {
  const auto th = adastab::plants::beam_thesis_table_5_14();
  const auto tha = adastab::plants::beam_thesis_table_5_14_average();
  const bool cmp = s.thesis_model();
  auto thesis_of = [&](const std::string& sc) -> const adastab::plants::BeamThesisResult* {
    for (const auto& r : th)
      if (adastab::plants::to_string(r.scenario) == sc) return &r;
    return nullptr;
  };
  Table t({"scenario", "T_f [s]", "passive", "thesis", "adaptive (LS)", "thesis", "optimal", "clipped_lqr", "skyhook",
           "J_opt [m^2 s]"});
  double sp = 0, sa = 0, sc_ = 0, ss = 0;
  int np = 0, na = 0, nc = 0, ns = 0;
  for (const auto& scn : scen) {
    auto cell = [&](const char* c, double& sum, int& cnt) -> std::string {
      const RunResult* r = find(runs, scn, c);
      if (!r) return "-";
      const double v = normalised(runs, *r);
      if (std::isfinite(v)) sum += v, ++cnt;
      return std::isfinite(v) ? fmt(v) : fmt(r->J) + " (J)";
    };
    const auto* tr = cmp ? thesis_of(scn) : nullptr;
    const RunResult* ol = find(runs, scn, "open_loop_optimal");
    const RunResult* any = nullptr;
    for (const auto& r : runs)
      if (r.scenario == scn) any = &r;
    t.add({scn, any ? fmt(any->sim.stop_time) : "-", cell("passive", sp, np), tr ? fmt(tr->passive) : "-",
           cell("lyapunov_switching", sa, na), tr ? fmt(tr->adaptive) : "-", ol ? "1" : "-",
           cell("clipped_lqr", sc_, nc), cell("skyhook", ss, ns), ol ? fmt(ol->J) : "-"});
  }
  auto avg = [](double s, int n) { return n ? fmt(s / n) : std::string("-"); };
  if (scen.size() > 1)
    t.add({"average", "", avg(sp, np), cmp && scen.size() == 4 ? fmt(tha.passive) : "-", avg(sa, na),
           cmp && scen.size() == 4 ? fmt(tha.adaptive) : "-", "", avg(sc_, nc), avg(ss, ns), ""});
  t.print(os);
  if (!cmp) os << "  (thesis figures omitted: modes, layout, zeta or horizon differ from the thesis' setting)\n";
}

void print_report(std::ostream& os, const std::vector<RunResult>& runs, const std::vector<std::string>& scen,
                  const Settings& s) {
  const auto bp = s.beam_parameters();
  os << "Beam under a moving load (thesis Sec. 5.3): n = " << s.modes << " modes, supports at";
  for (double f : bp.support_fractions) os << " " << f;
  os << " L (layout '" << s.layout << "'";
  if (s.layout == "staggered")
    os << ": Table 5.12 prints 0.205 L four times; the equidistant 0.2/0.4/0.6/0.8 L"
          " (docs/interpretations.md#beam-support-positions) leaves mode 5 undamped"
          " (every support on its node), so the default reads 0.205 as the spacing";
  os << ")\n";
  os << "  sampling h = " << s.h << " s, Lyapunov switching alpha = -(max(0, Re lambda(F)) + " << s.alpha_margin
     << ") 1/s, base control u0 = " << s.u0 << " (h and alpha are not stated in the thesis: --sweep)\n";
  os << "  open-loop optimum: control grid ~" << s.ol_h << " s, FOH load with " << s.ol_substeps
     << " sample(s) per interval, NLopt LBFGS <= " << s.ol_max_evaluations
     << " evaluations, replayed through the same CVODE plant as every other row\n";
  os << "  J = int_0^Tf int_0^L w^2 dxi dt (Eq. 5.78, the engine's integral; CVODE rtol " << s.rtol << ", atol "
     << s.atol << ")\n\n";
  os << "Table 5.14: J(T_f) / J(open-loop optimum), measured beside the thesis\n";
  print_table_5_14(os, runs, scen, s);
  bool any_ol = false;
  for (const auto& r : runs)
    if (r.controller == "open_loop_optimal") {
      if (!any_ol) {
        os << "\nOpen-loop optimisation\n";
        any_ol = true;
      }
      os << "  " << r.scenario << ": grid " << fmt(r.ol.h, 4) << " s (N = " << r.ol.N << "), start '" << r.ol.start
         << "' (J " << fmt(r.ol.J_start) << "), " << r.ol.evaluations << " evaluations, " << fmt(r.ol.seconds, 3)
         << " s, " << r.ol.status << ", |pg| " << fmt(r.ol.projected_gradient, 2) << "; J on its FOH load "
         << fmt(r.ol.J_internal, 6) << ", replayed on the exact load " << fmt(r.J, 6) << "\n";
      for (const auto& st : r.ol.starts)
        os << "    start '" << st.name << "': J " << fmt(st.J_start) << " -> " << fmt(st.J_end, 6) << " ("
           << st.evaluations << " evaluations, " << st.status << ")\n";
      if (r.ol.starts.size() > 1)
        os << "    best of " << r.ol.starts.size() << " starts: " << fmt(r.ol.J_internal, 6) << ", "
           << fmt(100.0 * (1.0 - r.ol.J_internal / r.ol.J_cheapest_start), 3)
           << " % below the cheapest candidate's optimum\n";
      if (!r.note.empty()) os << "    note: " << r.note << "\n";
    }
  os << "\nPer run: J [m^2 s], controller update time mean / max [us], wall time [s]\n";
  Table t({"scenario", "controller", "J", "J/J_opt", "update mean", "update max", "wall", "status"});
  for (const auto& r : runs)
    t.add({r.scenario, r.controller, fmt(r.J, 6), fmt(normalised(runs, r)), fmt(r.sim.update_time_mean_us, 3),
           fmt(r.sim.update_time_max_us, 3), fmt(r.seconds, 3), r.status});
  t.print(os);
  for (const auto& r : runs)
    if (r.status != "ok") os << "  " << r.scenario << "/" << r.controller << " stopped early; partial results kept\n";
}

std::vector<SweepPoint> sweep(const std::vector<std::string>& scen, const std::vector<RunResult>& runs,
                              const Settings& s, const std::vector<double>& hs, const std::vector<double>& alphas,
                              const std::vector<double>& u0s) {
  std::vector<SweepPoint> out;
  for (const auto& scn : scen) {
    const Scenario sc = make_scenario(scn, s);
    const RunResult* ol = find(runs, scn, "open_loop_optimal");
    const RunResult* pa = find(runs, scn, "passive");
    double norm = std::numeric_limits<double>::quiet_NaN();
    std::string nname = "-";
    if (ol) norm = ol->J, nname = "open_loop_optimal";
    else if (pa) norm = pa->J, nname = "passive";
    for (double u0 : u0s)
      for (double h : hs)
        for (double a : alphas) {
          auto c = make_lyapunov_switching(sc, s, a, u0);
          const RunResult r = simulate_controller(sc, s, *c, "lyapunov_switching", h);
          out.push_back({scn, h, a, u0, r.J, r.J / norm, nname});
        }
  }
  return out;
}

void print_sweep(std::ostream& os, const std::vector<SweepPoint>& pts, const std::vector<std::string>& scen,
                 const std::vector<double>& hs, const std::vector<double>& alphas,
                 const std::vector<double>& u0s) {
  if (pts.empty()) return;
  os << "\nSensitivity of the adaptive law to the unstated h and alpha: J_LS / J_" << pts.front().normaliser << "\n";
  for (double u0 : u0s) {
    for (const auto& scn : scen) {
      std::vector<std::string> hdr{scn + " (u0 = " + fmt(u0) + ")"};
      for (double a : alphas) hdr.push_back("alpha " + fmt(a));
      Table t(hdr);
      for (double h : hs) {
        std::vector<std::string> row{"h = " + fmt(h) + " s"};
        for (double a : alphas)
          for (const auto& p : pts)
            if (p.scenario == scn && p.h == h && p.alpha == a && p.u0 == u0) row.push_back(fmt(p.J_normalised));
        t.add(row);
      }
      t.print(os);
    }
  }
}

}  // namespace beam
}  // namespace adastab_examples
