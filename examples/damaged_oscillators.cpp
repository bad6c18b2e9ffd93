// damaged_oscillators: thesis Sec. 5.4 -- two oscillators lose the stiffness
// k3 = 30 -> 0.3 N/m at Ts = 30 s; policy iteration (Algorithm 4.1) against
// the LQR designed for the undamaged plant. Prints the thesis' figures beside
// the measured ones, writes CSV time series and, with --json, a summary.
//
//   damaged_oscillators                      # the thesis' settings, out/damaged_oscillators
//   damaged_oscillators --controller lqr --T-end 400   # watch the LQR diverge (stops at the threshold)
//   damaged_oscillators --quick --json s.json          # short run for ctest
//
// Exit status: 0 done (also when a run stopped early: its partial results are
// reported), 2 bad input (unknown names, out-of-range values, unwritable
// folder), 1 anything unexpected.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include "common/oscillators_study.hpp"
#include "common/study_main.hpp"

int main(int argc, char** argv) {
  using namespace adastab_examples;
  using namespace adastab_examples::oscillators;
  Settings s;
  std::string scenario = "all", controllers = "all", out_dir = "out/damaged_oscillators", json_path;
  bool quick = false;
  std::string restart = "initial";

  CLI::App app{"Damaged oscillators (thesis Sec. 5.4): policy iteration vs LQR after a stiffness loss."};
  app.get_formatter()->column_width(34);
  app.add_option("--scenario", scenario, "scenario: stiffness_loss or all")->capture_default_str();
  app.add_option("--controller", controllers, "comma list of policy_iteration, lqr, or all")->capture_default_str();
  app.add_option("--h", s.h, "policy iteration: adaptation period h = N dt [s] (thesis 1.65)")->capture_default_str();
  app.add_option("--N", s.measurements, "policy iteration: measurements per interval (>= 10; thesis 10)")
      ->capture_default_str();
  app.add_option("--substeps", s.substeps, "controller samples per measurement spacing dt = h/N (ZOH)")
      ->capture_default_str();
  app.add_option("--Ts", s.Ts, "damage time [s] (thesis 30)")->capture_default_str();
  app.add_option("--T-end", s.T_end, "end of the simulation [s] (thesis 60)")->capture_default_str();
  app.add_option("--k3", s.k3, "stiffness k3 before the damage [N/m] (thesis 30)")->capture_default_str();
  app.add_option("--k3-damaged", s.k3_damaged, "stiffness k3' after the damage [N/m] (thesis 0.3)")
      ->capture_default_str();
  app.add_option("--eps-stop", s.eps_stop,
                 "relative convergence threshold (docs/interpretations.md#excitation-guard)")
      ->capture_default_str();
  app.add_option("--eps-start", s.eps_start, "relative change-detection threshold")->capture_default_str();
  app.add_option("--restart", restart, "after a detected change restart from: initial (K0, thesis) or held")
      ->capture_default_str()
      ->check(CLI::IsMember({"initial", "held"}));
  app.add_flag("--no-reset", [&](std::int64_t) { s.reset_state = false; },
               "do not reset the state to x0 at Ts (the thesis resets)");
  app.add_option("--divergence-threshold", s.divergence_threshold,
                 "stop a run when ||x||_inf exceeds this (partial results kept)")
      ->capture_default_str();
  app.add_option("--fault", s.fault_specs, fault_option_help());
  app.add_option("--out", out_dir, "output folder for the CSV files")->capture_default_str();
  app.add_option("--json", json_path, "write a machine-readable summary to this file");
  app.add_option("--csv-stride", s.csv_stride, "write every k-th sample to the CSV files")->capture_default_str();
  app.add_flag("--quick", quick, "short run for ctest: Ts = 15 s, T_end = 30 s, 20 substeps");

  if (const int status = parse_study_options(app, argc, argv, "damaged_oscillators"); status >= 0) return status;

  return run_study("damaged_oscillators", [&]() -> int {
    if (quick) {
      s.Ts = 15;
      s.T_end = 30;
      s.substeps = 20;
    }
    s.held_restart = restart == "held";
    const auto scenarios = select_names(scenario, scenario_names(), "scenario");
    const auto names = select_names(controllers, controller_names(), "controller");
    s.faults = parse_faults(s.fault_specs);  // UsageError naming the bad token: exit 2
    s.validate();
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
        results.push_back(run(c, s));
        const RunResult& r = results.back();
        const std::string stem = (dir / ("oscillators_" + sc + "_" + c)).string();
        write_csv(stem + ".csv", r, s.csv_stride);
        if (c == "policy_iteration") write_gains_csv(stem + "_gains.csv", r);
        runs.push_back(to_run(r));
        if (r.status != "ok")
          std::cerr << "damaged_oscillators: run " << c << " stopped early: " << r.status
                    << " (partial results kept)\n";
      }
    }
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    print_report(std::cout, results, s);
    std::cout << "\nCSV time series in " << dir.string() << "/ (oscillators_<scenario>_<controller>.csv); "
              << "wall time " << fmt(elapsed, 3) << " s\n";
    if (!json_path.empty()) {
      nlohmann::json settings = s.to_json();
      settings["quick"] = quick;
      settings["wall_time_s"] = elapsed;
      write_json_summary(json_path, "damaged_oscillators", runs, settings);
      std::cout << "JSON summary: " << json_path << "\n";
    }
    return 0;
  });
}
