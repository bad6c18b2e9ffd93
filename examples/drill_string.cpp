// drill_string: thesis Sec. 5.1 -- a drilling machine (DC motor + 4 rigid
// bodies) with stick-slip friction at the bit, steered to w_d = 10 rad/s by the
// finite-horizon AR-LQR (Algorithm 3.3) and compared with the LQG (Algorithm
// 5.1); the infinite-horizon AR-LQR and the constant voltage u = u_d are extra
// rows. Prints the thesis' figures beside the measured ones, writes CSV time
// series and, with --json, a summary; --sweep adds the spectral sweep of
// Figs. 5.15-5.16.
//
//   drill_string                                   # all scenarios x controllers, out/drill_string
//   drill_string --scenario switched_friction --controller ar_lqr_finite,lqg
//   drill_string --scenario none --sweep           # the spectral sweep only
//   drill_string --quick --json s.json             # short run for ctest
//
// Exit status: 0 done (also when a run stopped early: its partial results are
// reported and written), 2 bad input (unknown names, out-of-range values,
// unwritable folder or file), 1 anything unexpected.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "common/drill_string_study.hpp"
#include "common/study_main.hpp"

int main(int argc, char** argv) {
  using namespace adastab_examples;
  using namespace adastab_examples::drill;
  Settings s;
  std::string scenario = "all", controllers = "all", out_dir = "out/drill_string", json_path, limits = "absolute";
  std::string sweep_parameter;
  std::vector<double> sweep_values;
  bool quick = false, sweep = false, no_progress = false;

  CLI::App app{"Drill string (thesis Sec. 5.1): finite-horizon AR-LQR vs LQG under stick-slip friction."};
  app.get_formatter()->column_width(36);
  app.add_option("--scenario", scenario,
                 "comma list of single_friction, noise_1, noise_200, switched_friction, two_frictions; all; "
                 "or none (with --sweep)")
      ->capture_default_str();
  app.add_option("--controller", controllers,
                 "comma list of ar_lqr_finite, ar_lqr_infinite, lqg, lqr (the LQG's gain on the measured state), "
                 "constant_voltage (u = u_d, uncontrolled reference), or all")
      ->capture_default_str();
  app.add_option("--h", s.h, "sampling period [s] (thesis 0.005)")->capture_default_str();
  app.add_option("--S", s.S, "AR identifier window S (thesis 220; >= n_max + 1)")->capture_default_str();
  app.add_option("--S-min", s.S_min, "samples before the first AR model (thesis 40; 2 n_max + 1 .. S)")
      ->capture_default_str();
  app.add_option("--n-max", s.n_max, "highest AR order (thesis 3)")->capture_default_str();
  app.add_option("--horizon", s.horizon, "LQR horizon i_T of ar_lqr_finite in samples (thesis 300; >= 1)")
      ->capture_default_str();
  app.add_option("--beta", s.beta, "ar_lqr_infinite: shift threshold beta in (0, 1)")->capture_default_str();
  app.add_option("--duration", s.duration,
                 "simulated time [s]; 0 = the scenario's (8 s; 9 s for switched_friction)")
      ->capture_default_str();
  app.add_option("--limits", limits,
                 "which voltage is clipped to [-200, 200] V: absolute (u_d + u_eps,"
                 " docs/interpretations.md#lqg-and-drill-string-misprints) or error "
                 "(u_eps)")
      ->capture_default_str()
      ->check(CLI::IsMember({"absolute", "error"}));
  app.add_option("--rtol", s.rtol, "CVODE relative tolerance")->capture_default_str();
  app.add_option("--atol", s.atol, "CVODE absolute tolerance")->capture_default_str();
  app.add_option("--divergence-threshold", s.divergence_threshold,
                 "stop a run when ||eps||_inf exceeds this (partial results kept)")
      ->capture_default_str();
  app.add_option("--z-noise-std", s.z_noise_std,
                 "Gaussian sensor noise on the measured friction [N m]; 0 = exact, as in the thesis (see "
                 "docs/reproduction_drill_string.md: the default keeps the AR regression well posed)")
      ->capture_default_str();
  app.add_option("--seed", s.noise_seed, "seed of the friction noise (noise_1, noise_200) and of --z-noise-std")->capture_default_str();
  app.add_option("--noise-hold", s.noise_hold,
                 "hold time of the friction noise [s], an integer multiple of --h; 0 = h (not stated in the thesis)")
      ->capture_default_str();
  app.add_option("--fault", s.fault_specs, fault_option_help());
  app.add_option("--out", out_dir, "output folder for the CSV files")->capture_default_str();
  app.add_option("--json", json_path, "write a machine-readable summary to this file (default: none)");
  app.add_option("--csv-stride", s.csv_stride, "write every k-th sample to the CSV files")->capture_default_str();
  app.add_flag("--quick", quick,
               "short run for ctest: every scenario cut to 3 s (switch at 1 s kept), sweep of 3 points "
               "in [0.5, 5] Hz");
  app.add_flag("--sweep", sweep,
               "also run the spectral sweep of Figs. 5.15-5.16 (the selected controllers except "
               "constant_voltage); writes drill_string_sweep.csv");
  app.add_option("--sweep-points", s.sweep_points, "sweep: number of log-spaced frequencies")->capture_default_str();
  app.add_option("--sweep-f-min", s.sweep_f_min, "sweep: lowest frequency [Hz]")->capture_default_str();
  app.add_option("--sweep-f-max", s.sweep_f_max, "sweep: highest frequency [Hz]")->capture_default_str();
  app.add_option("--sweep-amplitude", s.sweep_amplitude, "sweep: torque amplitude at the bit [N m]")
      ->capture_default_str();
  app.add_option("--sweep-settle", s.sweep_settle_min,
                 "sweep: settling time before the amplitude fit, at least (and >= 3 periods) [s]")
      ->capture_default_str();
  app.add_option("--c-v2", s.c_v2,
                 "switched_friction: Stribeck steepness c_v of the second friction stage [s/rad] (Table 5.3: 0.05)");
  app.add_option("--T-B2", s.T_B2,
                 "switched_friction: static friction T_B of the second stage [N m] (Table 5.3: 310.5518)");
  app.add_option("--switch-time", s.switch_time, "switched_friction: time of the friction switch [s] (thesis 1)");
  app.add_option("--lqg-V", s.lqg_V, "LQG: V = lqg_V I_9 of Eq. (5.29)")->capture_default_str();
  app.add_option("--lqg-W", s.lqg_W, "LQG: W of Eq. (5.29)")->capture_default_str();
  app.add_option("--sweep-parameter", sweep_parameter,
                 "run switched_friction once per --sweep-values value of one printed datum: c_v2, T_B2, "
                 "switch_time, lqg_V or lqg_W (the selected controllers); writes "
                 "drill_string_parameter_sweep.csv");
  app.add_option("--sweep-values", sweep_values, "values of --sweep-parameter (comma list)")->delimiter(',');
  app.add_flag("--no-progress", no_progress, "no progress line on stderr (it is shown only on a terminal anyway)");

  if (const int status = parse_study_options(app, argc, argv, "drill_string"); status >= 0) return status;

  return run_study("drill_string", [&]() -> int {
    if (quick) {
      if (s.duration == 0) s.duration = 3;
      s.sweep_points = 3;
      s.sweep_f_min = 0.5;
      s.sweep_f_max = 5;
    }
    s.show_progress = !no_progress;
    s.limits_on_error = limits == "error";
    s.faults = parse_faults(s.fault_specs);  // UsageError naming the bad token: exit 2
    s.validate();
    const std::vector<std::string> scenarios =
        scenario == "none" ? std::vector<std::string>{} : select_names(scenario, scenario_names(), "scenario");
    const auto names = select_names(controllers, controller_names(), "controller");
    if (!sweep_parameter.empty()) {
      if (sweep_values.empty()) throw UsageError("--sweep-parameter needs --sweep-values");
      for (double v : sweep_values) (void)with_parameter(s, sweep_parameter, v);  // names the bad value now
    } else if (!sweep_values.empty()) {
      throw UsageError("--sweep-values needs --sweep-parameter");
    }
    if (scenarios.empty() && !sweep && sweep_parameter.empty())
      throw UsageError("--scenario none runs nothing without --sweep or --sweep-parameter");
    const auto dir = prepare_output_dir(out_dir);
    if (!json_path.empty()) {
      // Fail now, not after the simulations, when the summary cannot be written.
      std::ofstream probe(json_path + ".tmp");
      if (!probe) throw UsageError("cannot write JSON summary '" + json_path + "'");
      probe.close();
      std::remove((json_path + ".tmp").c_str());
    }

    const auto t0 = std::chrono::steady_clock::now();
    std::vector<RunResult> results;
    std::vector<Run> runs;
    for (const auto& sc : scenarios) {
      for (const auto& c : names) {
        results.push_back(run(sc, c, s));
        const RunResult& r = results.back();
        write_csv((dir / ("drill_string_" + sc + "_" + c + ".csv")).string(), r, s.csv_stride);
        runs.push_back(to_run(r));
        if (r.status != "ok")
          std::cerr << "drill_string: run " << sc << " / " << c << " stopped early: " << r.status
                    << " (partial results kept)\n";
      }
    }
    const double t_runs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!results.empty()) print_report(std::cout, results, s);
    double t_sweep = 0;
    if (sweep) {
      const auto ts = std::chrono::steady_clock::now();
      const auto pts = run_sweep(names, s, &std::cerr);
      t_sweep = std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
      write_sweep_csv((dir / "drill_string_sweep.csv").string(), pts);
      print_sweep_report(std::cout, pts, s);
      const auto sr = sweep_runs(pts);
      runs.insert(runs.end(), sr.begin(), sr.end());
      for (const auto& p : pts)
        if (p.status != "ok")
          std::cerr << "drill_string: sweep " << p.controller << " at " << p.f << " Hz stopped early: " << p.status
                    << "\n";
    }
    if (!sweep_parameter.empty()) {
      const auto pts = run_parameter_sweep(sweep_parameter, sweep_values, names, s, s.show_progress ? &std::cerr : nullptr);
      write_parameter_sweep_csv((dir / "drill_string_parameter_sweep.csv").string(), pts);
      print_parameter_sweep_report(std::cout, pts, s);
      for (const auto& p : pts) {
        Run r = to_run(p.run);
        r.scenario = "parameter_sweep";
        r.metrics["sweep_value"] = p.value;
        runs.push_back(std::move(r));
      }
    }
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << "\nCSV time series in " << dir.string() << "/ (drill_string_<scenario>_<controller>.csv"
              << (sweep ? ", drill_string_sweep.csv" : "") << "); wall time " << fmt(elapsed, 3) << " s";
    if (sweep && !results.empty())
      std::cout << " (scenarios " << fmt(t_runs, 3) << " s, sweep " << fmt(t_sweep, 3) << " s)";
    std::cout << "\n";
    if (!json_path.empty()) {
      nlohmann::json settings = s.to_json();
      settings["quick"] = quick;
      settings["sweep"] = sweep;
      if (!sweep_parameter.empty()) settings["sweep_parameter"] = sweep_parameter;
      settings["wall_time_s"] = elapsed;
      write_json_summary(json_path, "drill_string", runs, settings);
      std::cout << "JSON summary: " << json_path << "\n";
    }
    return 0;
  });
}
