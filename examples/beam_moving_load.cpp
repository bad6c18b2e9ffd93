// beam_moving_load: thesis Sec. 5.3 -- a simply supported beam on four
// semi-active supports under a moving load; the adaptive Lyapunov switching
// law (Algorithm 3.5) against maximal passive damping, the open-loop optimum
// (the yardstick of Table 5.14), the clipped-optimal LQR and skyhook.
// Prints Table 5.14 (costs normalised by the open-loop optimum) beside the
// thesis' values, writes CSV time series and, with --json, a summary;
// --sweep adds the sensitivity to the unstated h and alpha.
//
//   beam_moving_load                                   # all four scenarios, out/beam_moving_load
//   beam_moving_load --scenario constant_speed --sweep
//   beam_moving_load --full                            # finer open-loop grid, more iterations (slow)
//
// Exit status: 0 done (a run that stopped early is reported with its partial
// results), 2 bad input (unknown names, out-of-range values, unwritable
// folder, a model the chosen controller cannot be built for), 1 unexpected.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <exception>
#include <iostream>
#include <sstream>
#include <string>

#include "common/beam_study.hpp"
#include "common/study_main.hpp"

namespace {
std::vector<double> parse_list(const std::string& text, const char* opt) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    try {
      std::size_t pos = 0;
      const double x = std::stod(item, &pos);
      if (pos != item.size()) throw std::invalid_argument(item);
      if (!(std::isfinite(x) && x > 0)) throw std::invalid_argument(item);
      v.push_back(x);
    } catch (const std::exception&) {
      throw adastab_examples::UsageError(std::string(opt) + ": '" + item + "' is not a finite number > 0");
    }
  }
  if (v.empty()) throw adastab_examples::UsageError(std::string(opt) + " needs at least one value");
  return v;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace adastab_examples;
  using namespace adastab_examples::beam;
  Settings s;
  std::string scenario = "all", controllers = "all", out_dir = "out/beam_moving_load", json_path;
  bool quick = false, full = false, do_sweep = false;
  std::string sweep_h = "0.01,0.02,0.05,0.1,0.2", sweep_alpha = "0.01,0.03,0.1,0.3,1", sweep_u0 = "1";

  CLI::App app{"Beam under a moving load (thesis Sec. 5.3): semi-active Lyapunov switching vs passive, open-loop "
               "optimal, clipped LQR and skyhook."};
  app.get_formatter()->column_width(36);
  app.add_option("--scenario", scenario,
                 "comma list of accelerating, constant_speed, decelerating_stop, stop_and_go, or all")
      ->capture_default_str();
  app.add_option("--controller", controllers,
                 "comma list of passive, lyapunov_switching, open_loop_optimal, clipped_lqr, skyhook, or all")
      ->capture_default_str();
  app.add_option("--h", s.h, "controller sampling period [s] (not stated in the thesis)")->capture_default_str();
  app.add_option("--alpha", s.alpha_margin,
                 "Lyapunov switching: alpha = -(max(0, Re lambda(F)) + this) [1/s] (not stated in the thesis)")
      ->capture_default_str();
  app.add_option("--u0", s.u0, "Lyapunov switching base control u0* in [-1, 1] (Sec. 3.4: u0* = 1, maximal damping)")
      ->capture_default_str();
  app.add_option("--modes", s.modes, "sine modes n of the beam (thesis 5)")->capture_default_str();
  app.add_option("--layout", s.layout,
                 "supports: staggered (0.205 j L), equidistant (0.2 j L: mode 5 undamped), table_literal (4 x 0.205 L)")
      ->capture_default_str();
  app.add_option("--zeta", s.zeta, "structural damping ratio of every mode (thesis 0)")->capture_default_str();
  app.add_option("--horizon", s.horizon, "T_f [s] for every scenario (0: Table 5.13)")->capture_default_str();
  app.add_option("--ol-h", s.ol_h, "open-loop optimum: control grid [s] (rounded so that N h = T_f)")
      ->capture_default_str();
  app.add_option("--ol-substeps", s.ol_substeps, "open-loop optimum: FOH load samples per control interval")
      ->capture_default_str();
  app.add_option("--ol-max-evals", s.ol_max_evaluations, "open-loop optimum: LBFGS evaluation cap")
      ->capture_default_str();
  app.add_option("--ol-max-seconds", s.ol_max_seconds, "open-loop optimum: time cap per start [s] (0: none)")
      ->capture_default_str();
  app.add_option("--ol-multistart", s.ol_multistart,
                 "open-loop optimum: extra random starts after the cheapest candidate's")
      ->capture_default_str();
  app.add_option("--ol-starts", s.ol_starts,
                 "open-loop optimum: all (LBFGS from every candidate: centre, passive, each run's averaged "
                 "control; the best is the yardstick) or cheapest (from the lowest-J candidate only)")
      ->capture_default_str();
  app.add_option("--clipped-r", s.clipped_r, "clipped LQR: force weight R = r I [1/N^2]")->capture_default_str();
  app.add_option("--rtol", s.rtol, "CVODE relative tolerance")->capture_default_str();
  app.add_option("--atol", s.atol, "CVODE absolute tolerance")->capture_default_str();
  app.add_flag("--sweep", do_sweep, "also run Lyapunov switching over the --sweep-h x --sweep-alpha x --sweep-u0 grid");
  app.add_option("--sweep-h", sweep_h, "sampling periods of the sweep [s]")->capture_default_str();
  app.add_option("--sweep-alpha", sweep_alpha, "alpha margins of the sweep [1/s]")->capture_default_str();
  app.add_option("--sweep-u0", sweep_u0, "base controls u0* of the sweep (values in [-1, 1])")->capture_default_str();
  app.add_option("--fault", s.fault_specs, fault_option_help());
  app.add_option("--out", out_dir, "output folder for the CSV files")->capture_default_str();
  app.add_option("--json", json_path, "write a machine-readable summary to this file");
  app.add_option("--csv-stride", s.csv_stride, "write every k-th sample to the CSV files")->capture_default_str();
  app.add_flag("--quick", quick,
               "short run for ctest: constant_speed only unless --scenario is given, open-loop grid 0.4 s, 60 "
               "evaluations");
  app.add_flag("--full", full, "slower, tighter yardstick: open-loop grid 0.05 s, 2 load samples per interval, "
                               "3000 evaluations");

  if (const int status = parse_study_options(app, argc, argv, "beam_moving_load"); status >= 0) return status;

  return run_study("beam_moving_load", [&]() -> int {
    if (quick && full) throw UsageError("--quick and --full exclude each other");
    if (quick) {
      if (app.count("--scenario") == 0) scenario = "constant_speed";
      if (app.count("--ol-h") == 0) s.ol_h = 0.4;
      if (app.count("--ol-max-evals") == 0) s.ol_max_evaluations = 60;
      sweep_h = app.count("--sweep-h") ? sweep_h : "0.02,0.1";
      sweep_alpha = app.count("--sweep-alpha") ? sweep_alpha : "0.01,1";
      sweep_u0 = app.count("--sweep-u0") ? sweep_u0 : "1";
    }
    if (full) {
      if (app.count("--ol-h") == 0) s.ol_h = 0.05;
      if (app.count("--ol-substeps") == 0) s.ol_substeps = 2;
      if (app.count("--ol-max-evals") == 0) s.ol_max_evaluations = 3000;
    }
    const auto scen = select_names(scenario, scenario_names(), "scenario");
    const auto names = select_names(controllers, controller_names(), "controller");
    s.faults = parse_faults(s.fault_specs);  // UsageError naming the bad token: exit 2
    s.validate();
    std::vector<double> hs, alphas, u0s;
    if (do_sweep) {
      hs = parse_list(sweep_h, "--sweep-h");
      alphas = parse_list(sweep_alpha, "--sweep-alpha");
      // u0 may be 0: parse by hand
      std::stringstream ss(sweep_u0);
      std::string item;
      while (std::getline(ss, item, ',')) {
        if (item.empty()) continue;
        char* end = nullptr;
        const double v = std::strtod(item.c_str(), &end);
        if (end == item.c_str() || *end != '\0' || !(v >= -1 && v <= 1))
          throw UsageError("--sweep-u0: '" + item + "' is not a number in [-1, 1]");
        u0s.push_back(v);
      }
      if (u0s.empty()) throw UsageError("--sweep-u0 needs at least one value");
    }
    const auto dir = prepare_output_dir(out_dir);
    if (!json_path.empty()) {
      std::ofstream probe(json_path + ".tmp");
      if (!probe) throw UsageError("cannot write JSON summary '" + json_path + "'");
      probe.close();
      std::remove((json_path + ".tmp").c_str());
    }
    // Model checks the controllers rely on, before any long computation.
    {
      const Scenario sc = make_scenario(scen.front(), s);
      const auto undamped = sc.beam.modes_at_support_nodes();
      if (!undamped.empty() && s.zeta == 0) {
        std::ostringstream os;
        os << "layout '" << s.layout << "' puts every support on a node of mode(s)";
        for (auto l : undamped) os << " " << l;
        os << ": those modes are undamped for every control, A + sum u_j B_j is not Hurwitz (Assumption 3.5) and "
              "the semi-active laws cannot be built; use --layout staggered, fewer --modes, or --zeta > 0";
        throw UsageError(os.str());
      }
    }

    const auto t0 = std::chrono::steady_clock::now();
    std::vector<RunResult> runs;
    for (const auto& sc_name : scen) {
      auto rs = run_scenario(sc_name, names, s);
      const Scenario sc = make_scenario(sc_name, s);
      for (auto& r : rs) {
        write_csv((dir / ("beam_" + sc_name + "_" + r.controller + ".csv")).string(), sc, r, s.csv_stride);
        if (r.status != "ok")
          std::cerr << "beam_moving_load: " << sc_name << "/" << r.controller << " stopped early: " << r.status
                    << " (partial results kept)\n";
        runs.push_back(std::move(r));
      }
    }
    std::vector<SweepPoint> pts;
    if (do_sweep) pts = sweep(scen, runs, s, hs, alphas, u0s);
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    print_report(std::cout, runs, scen, s);
    print_sweep(std::cout, pts, scen, hs, alphas, u0s);
    std::cout << "\nCSV time series in " << dir.string() << "/ (beam_<scenario>_<controller>.csv); wall time "
              << fmt(elapsed, 3) << " s\n";
    if (!json_path.empty()) {
      std::vector<Run> jr;
      for (const auto& r : runs) jr.push_back(to_run(runs, r));
      nlohmann::json settings = s.to_json();
      settings["quick"] = quick;
      settings["full"] = full;
      settings["wall_time_s"] = elapsed;
      if (!pts.empty()) {
        nlohmann::json sw = nlohmann::json::array();
        for (const auto& p : pts)
          sw.push_back({{"scenario", p.scenario}, {"h", p.h}, {"alpha_margin", p.alpha}, {"u0", p.u0}, {"J", p.J},
                        {"J_normalised", std::isfinite(p.J_normalised) ? nlohmann::json(p.J_normalised) : nlohmann::json()},
                        {"normaliser", p.normaliser}});
        settings["sweep"] = sw;
      }
      write_json_summary(json_path, "beam_moving_load", jr, settings);
      std::cout << "JSON summary: " << json_path << "\n";
    }
    return 0;
  });
}
