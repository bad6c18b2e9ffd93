// building20: thesis Sec. 5.2 -- the 20-storey benchmark building under
// earthquakes, the finite-element reference model (RM) as the plant, the
// infinite-horizon AR-LQR on the Kalman estimate of the identified 20-DOF
// model (SM) against LQG and H-infinity at equal control effort (Table 5.6),
// the finite-horizon AR-LQR as an extra row. Prints Tables 5.8-5.11 measured
// beside the thesis', writes CSV time series (Figs. 5.29-5.36:
// scripts/plot_building20.py) and, with --json, a summary.
//
//   building20                                        # all four excitations, all controllers
//   building20 --scenario el_centro --controller ar_lqr_infinite,lqg
//   building20 --scenario record --record my.csv      # a user record (time [s], acceleration [m/s^2])
//   building20 --quick --json s.json                  # short run for ctest
//
// Exit status: 0 done (also when a run stopped early: its partial results are
// reported and written), 2 bad input (unknown names, out-of-range values, a
// bad record file, unwritable folder or file), 1 anything unexpected.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include "common/building20_study.hpp"
#include "common/study_main.hpp"

int main(int argc, char** argv) {
  using namespace adastab_examples;
  using namespace adastab_examples::building;
  Settings s;
  std::string scenario = "all", controllers = "all", out_dir = "out/building20", json_path;
  bool quick = false, no_progress = false;

  CLI::App app{"20-storey building (thesis Sec. 5.2): AR-LQR vs LQG vs H-infinity at equal effort, FE model as plant."};
  app.get_formatter()->column_width(36);
  app.add_option("--scenario", scenario,
                 "comma list of el_centro, kobe, sine, polyharmonic, record (needs --record), or all (the four)")
      ->capture_default_str();
  app.add_option("--controller", controllers,
                 "comma list of ar_lqr_infinite, ar_lqr_finite, lqg, hinf, uncontrolled (u = 0, reference), or all; "
                 "ar_lqr_infinite always runs with lqg/hinf (effort target, normalisation)")
      ->capture_default_str();
  app.add_option("--h", s.h, "sampling period = sensor delay [s] (thesis 0.01)")->capture_default_str();
  app.add_option("--S", s.S, "AR identifier window S (thesis 750; >= n_max + 1)")->capture_default_str();
  app.add_option("--S-min", s.S_min, "samples before the first AR model (not in the thesis; >= 2 n_max + 1)")
      ->capture_default_str();
  app.add_option("--n-max", s.n_max, "highest AR order (thesis 9)")->capture_default_str();
  app.add_option("--alpha,--beta", s.beta,
                 "alpha shift of ar_lqr_infinite: alpha = beta / rho(A_z) when rho >= beta (Alg. 3.4 step 7; value "
                 "not stated in the thesis), in (0, 1)")
      ->capture_default_str();
  app.add_option("--alpha-policy", s.alpha_policy,
                 "cached (alpha rounded down onto the library's precomputed grid, 1 - alpha within 10 % of the exact one, allocation-free) or exact (alpha = beta / rho, "
                 "DARE re-solved when alpha changes)")
      ->capture_default_str();
  app.add_option("--ar-refine", s.ar_refine,
                 "on (the identifier refines ill-conditioned windows, the default) or off (plain normal "
                 "equations; a diagnostic)")
      ->capture_default_str();
  app.add_option("--plant", s.plant,
                 "rm (the finite-element frame, the thesis' plant) or sm (the simplified model the controllers "
                 "are designed on; a diagnostic without model mismatch)")
      ->capture_default_str();
  app.add_option("--state", s.state,
                 "estimate (the AR controllers act on the Kalman estimate, the thesis) or exact (on the SM "
                 "plant's state and ground acceleration without delay; needs --plant sm; a diagnostic)")
      ->capture_default_str();
  app.add_option("--horizon", s.horizon, "horizon i_T of ar_lqr_finite in samples (thesis: ~5000 needed; >= 1)")
      ->capture_default_str();
  app.add_option("--max-growth", s.max_growth,
                 "ar_lqr_finite: plain LQR while the identified disturbance model would grow by more than this over "
                 "the horizon, rho(A_z)^(i_T - 1) (0: no limit, the literal Algorithm 3.3)")
      ->capture_default_str();
  app.add_option("--R", s.r, "R = r I of the adaptive controllers (thesis 5e6, Eq. (5.50))")->capture_default_str();
  app.add_option("--sm", s.sm,
                 "simplified model the controllers use: identified (from the RM, Appendix A) or wasilewski (the "
                 "thesis author's matrices)")
      ->capture_default_str();
  app.add_option("--duration", s.duration, "simulated time [s]; 0 = the thesis' T_f (50, 40, 15, 40 s)")
      ->capture_default_str();
  app.add_option("--record", s.record,
                 "user ground-motion record: two-column CSV, time [s], acceleration [m/s^2] (scenario 'record')");
  app.add_option("--noise", s.noise, "floor accelerometer noise std [m/s^2] (thesis: none)")->capture_default_str();
  app.add_option("--ground-noise", s.ground_noise, "ground accelerometer noise std [m/s^2]")->capture_default_str();
  app.add_option("--seed", s.seed, "noise seed")->capture_default_str();
  app.add_option("--effort-match", s.effort_match,
                 "LQG/H-inf R: rm (match ||u||_2 on the SM, refine on the RM), sm (SM only), thesis (Table 5.6)")
      ->capture_default_str();
  app.add_option("--match-tolerance", s.match_tolerance, "relative ||u||_2 tolerance of the effort match")
      ->capture_default_str();
  app.add_option("--substeps", s.substeps, "Newmark substeps of the RM per sample")->capture_default_str();
  app.add_option("--divergence-threshold", s.divergence_threshold,
                 "stop a run when ||x||_inf exceeds this [m, m/s, MN] (partial results kept)")
      ->capture_default_str();
  app.add_option("--data-dir", s.data_dir, "the project's data/ folder (benchmark20/, earthquakes/)")
      ->capture_default_str();
  app.add_option("--fault", s.fault_specs, fault_option_help());
  app.add_option("--out", out_dir, "output folder for the CSV files")->capture_default_str();
  app.add_option("--json", json_path, "write a machine-readable summary to this file (default: none)");
  app.add_option("--csv-stride", s.csv_stride, "write every k-th sample to the CSV files")->capture_default_str();
  app.add_flag("--quick", quick,
               "short run for ctest: 5 s of El Centro, ar_lqr_infinite, lqg, hinf, uncontrolled (unless "
               "--scenario/--controller are given), i_T = 500, SM-only effort match, H-inf gamma tolerance 1e-2");
  app.add_flag("--no-progress", no_progress, "no progress line on stderr (it is shown only on a terminal anyway)");

  if (const int status = parse_study_options(app, argc, argv, "building20"); status >= 0) return status;

  return run_study("building20", [&]() -> int {
    if (quick) {
      if (s.duration == 0) s.duration = 5;
      if (app.count("--scenario") == 0) scenario = "el_centro";
      if (app.count("--controller") == 0) controllers = "ar_lqr_infinite,lqg,hinf,uncontrolled";
      if (app.count("--horizon") == 0) s.horizon = 500;
      if (app.count("--effort-match") == 0) s.effort_match = "sm";
      s.hinf_gamma_tolerance = 1e-2;
    }
    s.show_progress = !no_progress;
    s.faults = parse_faults(s.fault_specs);  // UsageError naming the bad token: exit 2
    s.validate();
    std::vector<std::string> allowed_scenarios = scenario_names();
    allowed_scenarios.push_back("record");
    std::vector<std::string> scenarios =
        scenario == "all" ? scenario_names() : select_names(scenario, allowed_scenarios, "scenario");
    if (!s.record.empty() && scenario == "all") scenarios = {"record"};
    const auto names = select_names(controllers, controller_names(), "controller");
    if (!s.record.empty() || std::find(scenarios.begin(), scenarios.end(), "record") != scenarios.end()) {
      if (s.record.empty()) throw UsageError("scenario 'record' needs --record FILE");
      // Read and check the record now (exit 2 on a bad file, before any design).
      (void)adastab::io::load_ground_motion(s.record, s.h, s.duration);
    }
    const auto dir = prepare_output_dir(out_dir);
    if (!json_path.empty()) {
      std::ofstream probe(json_path + ".tmp");
      if (!probe) throw UsageError("cannot write JSON summary '" + json_path + "'");
      probe.close();
      std::remove((json_path + ".tmp").c_str());
    }

    const auto t0 = std::chrono::steady_clock::now();
    const Building b(s);
    std::cout << "20-storey building (thesis Sec. 5.2): RM " << b.rm_model.K.rows() << " DOFs + actuators ("
              << s.substeps << " Newmark substeps per sample), SM '" << s.sm << "' (" << b.sm.source << ")"
              << (b.identification_s > 0 ? ", identified in " + fmt(b.identification_s, 3) + " s" : "") << "\n"
              << "h = " << s.h << " s (sensor delay one sample), S = " << s.S << ", S_min = " << s.S_min
              << ", n_max = " << s.n_max << ", beta = " << s.beta << ", i_T = " << s.horizon << ", R = " << fmt(s.r)
              << " I; Kalman W = 1e-6 I, V = I; accelerometer noise " << fmt(s.noise) << " m/s^2; effort match '"
              << s.effort_match << "' (tolerance " << fmt(s.match_tolerance) << ")\n";
    if (s.plant == "sm" || s.state == "exact" || s.ar_refine == "off")
      std::cout << "DIAGNOSTIC settings, not the thesis': plant " << (s.plant == "sm" ? "the SM (no model mismatch)" : "the RM")
                << "; AR controllers on " << (s.state == "exact" ? "the SM's exact state, no delay" : "the Kalman estimate")
                << "; identifier refinement " << s.ar_refine << "\n";
    std::vector<RunResult> all;
    std::vector<Run> runs;
    for (const auto& sc : scenarios) {
      auto results = run_scenario(sc, names, b, s);
      for (const auto& r : results) {
        write_csv((dir / ("building20_" + sc + "_" + r.controller + ".csv")).string(), r, s.csv_stride,
                  b.sm.force_unit);
        runs.push_back(to_run(r));
        if (r.status != "ok")
          std::cerr << "building20: run " << sc << " / " << r.controller << " stopped early: " << r.status
                    << " (partial results kept)\n";
      }
      print_scenario_report(std::cout, results, s);
      std::cout << std::flush;
      all.insert(all.end(), results.begin(), results.end());
    }
    const double elapsed = detail::seconds_since(t0);
    std::cout << "\nCSV time series in " << dir.string() << "/ (building20_<scenario>_<controller>.csv); wall time "
              << fmt(elapsed, 4) << " s (setup " << fmt(b.setup_s, 3) << " s)\n";
    if (!json_path.empty()) {
      nlohmann::json settings = s.to_json();
      settings["quick"] = quick;
      settings["wall_time_s"] = elapsed;
      settings["rm_dofs"] = b.rm_model.K.rows();
      settings["sm_source"] = b.sm.source;
      write_json_summary(json_path, "building20", runs, settings);
      std::cout << "JSON summary: " << json_path << "\n";
    }
    return 0;
  });
}
