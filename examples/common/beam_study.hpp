// examples/common/beam_study.hpp -- the beam-under-a-moving-load study of
// thesis Sec. 5.3 (Table 5.12, Eqs. (5.59)-(5.94), Tables 5.13-5.14) on the
// sampled-data engine: plant, load scenarios, the five controllers, Table 5.14
// (each cost normalised by the open-loop optimum) beside the thesis' values,
// the sensitivity to the unstated h and alpha, CSV and JSON output. Used by
// examples/beam_moving_load.cpp and tests/examples/test_beam_example.cpp; the
// bodies are compiled once in beam_study.cpp (the adastab_studies library).
//
// Plant. plants::BeamMovingLoad (n = 5 sine modes, four semi-active supports;
// normalised control u_j in [-1, 1], Eq. (5.59)) simulated as a
// simulate::NonlinearPlant (SUNDIALS CVODE, BDF/Newton, analytic Jacobian):
//     x' = (A + sum_j u_j B_j) x + F(s(t)),      x(0) = 0,
// with the load's exact position s(t) (LoadMotion, Eqs. (5.91)-(5.94)) inside
// the right-hand side, so the forcing of Eq. (5.77) is integrated as it is,
// not sampled; u is held over each sample (ZOH). J = int_0^Tf x'Qx dt,
// Q = (2/L) blkdiag(I, 0) (Eq. (5.78)-(5.79)), is the engine's integral
// (a CVODE quadrature, under the same tolerances as the state).
//
// Supports: SupportLayout::staggered by default, a_j = 0.205 j L (0.205, 0.41,
// 0.615, 0.82 L). Table 5.12 prints 0.205 L four times (a transcription
// error); docs/interpretations.md#beam-support-positions's 0.2/0.4/0.6/0.8 L puts every support on a
// node of mode 5, which is then undamped for every control (Assumption 3.5
// fails and Lyapunov switching cannot be built). See docs/plant_beam.md.
//
// Controllers (names fixed by issue 6):
//  * passive            u = 1 (maximal damping, Sec. 5.3 comparative control 1);
//  * lyapunov_switching Algorithm 3.5 with the moving-load model of
//                       Eqs. (5.82)-(5.90) (gamma = [s, v] measured at t_k),
//                       base control u0* = 1 (Sec. 3.4: "in the majority of
//                       the damping controlled structures, the optimal
//                       passive strategy relies on the maximal admissible
//                       value, u0* = 1"; Theorem 3.5 then bounds the law by
//                       the passive row), alpha = -(max(0, Re lambda(F)) +
//                       alpha_margin), margin 0.1 1/s by default (chosen from
//                       the --sweep, see docs/reproduction_beam.md);
//  * open_loop_optimal  the control sequence minimising J with the whole
//                       load trajectory known (baseline::solve_open_loop_optimal:
//                       exact single shooting + adjoint gradient + NLopt
//                       LBFGS), piecewise constant on its own grid h_ol, then
//                       REPLAYED through the same plant and engine as the
//                       others (so all rows are measured alike);
//  * clipped_lqr        Dyke's clipped-optimal law on the LQR force of the
//                       undamped beam on its springs (R = r I, r in 1/N^2);
//  * skyhook            on/off, hooked to the support displacement-velocity
//                       product w(a_j) w_t(a_j) (the classical S_abs = S_rel
//                       degenerates to passive u = 1 on ground dampers, see
//                       docs/baselines_semi_active.md).
// Each cost is reported as J and J / J_open_loop_optimal (Table 5.14).
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <optional>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <memory>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "adastab/control/adaptive_controller.hpp"
#include "adastab/plants/beam_moving_load.hpp"
#include "adastab/simulate/loop.hpp"
#include "study_output.hpp"

namespace adastab_examples {
namespace beam {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using adastab::plants::BeamMovingLoad;
using adastab::plants::BeamScenario;
using adastab::plants::LoadMotion;

const std::vector<std::string>& scenario_names();
const std::vector<std::string>& controller_names();

/// The study's parameters. h and alpha are not stated by the thesis
/// (docs/interpretations.md#beam-horizons-h-and-alpha): the defaults are our choice, --sweep shows their effect.
struct Settings {
  double h = 0.05;             ///< controller sampling period [s]
  double alpha_margin = 0.1;   ///< Lyapunov switching: alpha = -(max(0, Re lambda(F)) + margin) [1/s]
  double u0 = 1.0;             ///< Lyapunov switching base control u0* (normalised, all supports)
  int modes = 5;               ///< sine modes n
  std::string layout = "staggered";
  double zeta = 0.0;           ///< structural damping ratio of every mode (thesis: 0)
  double horizon = 0.0;        ///< T_f override [s] (0: Table 5.13)
  // open-loop optimum
  double ol_h = 0.2;           ///< its control grid (adjusted so that N h_ol = T_f)
  int ol_substeps = 1;         ///< FOH load samples per control interval
  int ol_max_evaluations = 500;
  double ol_max_seconds = 0;   ///< per start (0: no limit)
  int ol_multistart = 0;       ///< extra random starts after the cheapest candidate's
  /// "all": LBFGS from every candidate start (the centre, passive, each other
  /// run's averaged control) and the best result is the yardstick; "cheapest":
  /// only from the candidate with the lowest J (one local optimum of the
  /// bilinear problem: the yardstick before multistart,
  /// docs/reproduction_beam.md, "The yardstick from several starts").
  std::string ol_starts = "all";
  // clipped LQR
  double clipped_r = 1e-10;    ///< R = r I on the damper forces [1/N^2]
  // integrator
  double rtol = 1e-8, atol = 1e-10;
  int csv_stride = 1;

  /// @throws UsageError naming the option.
  void validate() const;

  adastab::plants::BeamParameters<double> beam_parameters() const;
  /// The thesis' setting (Table 5.12 with the staggered supports, Table 5.13 horizons).
  bool thesis_model() const { return modes == 5 && layout == "staggered" && zeta == 0 && horizon == 0; }

  /// --fault: the specifications as given and the schedule parsed from them
  /// (docs/faults.md); every run of the study injects them.
  std::vector<std::string> fault_specs;
  adastab::simulate::FaultSchedule<double> faults;

  nlohmann::json to_json() const;
};

/// One scenario: the beam, the load motion and the horizon.
struct Scenario {
  std::string name;
  BeamMovingLoad<double> beam;
  LoadMotion<double> motion;
  double T_f;
};

Scenario make_scenario(const std::string& name, const Settings& s);

/// The open-loop optimisation's own record.
struct OpenLoopInfo {
  double h = 0;           ///< its grid (T_f / N)
  Eigen::Index N = 0;
  double J_internal = std::numeric_limits<double>::quiet_NaN();  ///< its own J (FOH-sampled load)
  double J_start = std::numeric_limits<double>::quiet_NaN();
  std::string start;      ///< which start found the yardstick
  /// One LBFGS run per start tried, in the order tried (the cheapest candidate first).
  struct Start {
    std::string name;
    double J_start = 0, J_end = 0;  ///< internal J (FOH load) before and after
    int evaluations = 0;
    std::string status;
  };
  std::vector<Start> starts;
  /// Internal J from the cheapest candidate alone (the one-start yardstick).
  double J_cheapest_start = std::numeric_limits<double>::quiet_NaN();
  int evaluations = 0;
  double seconds = 0;
  std::string status;
  bool converged = false;
  double projected_gradient = std::numeric_limits<double>::quiet_NaN();
  Mat U;                  ///< m x N
};

struct RunResult {
  std::string scenario, controller;
  adastab::simulate::SimulationResult<double> sim;
  Vec load_position, load_speed;   ///< per recorded sample
  double J = std::numeric_limits<double>::quiet_NaN();  ///< int_0^Tf x'Qx (engine)
  double seconds = 0;              ///< wall time of the simulation (and the optimisation)
  OpenLoopInfo ol;                 ///< open_loop_optimal only
  std::string status = "ok";
  std::string note;
};

/// Simulates `ctrl` on the scenario with sampling period h (the engine's loop).
RunResult simulate_controller(const Scenario& sc, const Settings& s, adastab::AdaptiveController<double>& ctrl,
                              const std::string& name, double h);

/// Lyapunov switching with the moving-load model (Algorithm 3.5).
std::unique_ptr<adastab::AdaptiveController<double>> make_lyapunov_switching(const Scenario& sc, const Settings& s,
                                                                             double alpha_margin, double u0);

/// The comparators (not the open-loop optimum).
std::unique_ptr<adastab::AdaptiveController<double>> make_controller(const std::string& name, const Scenario& sc,
                                                                     const Settings& s);

/// Runs a comparator (passive, lyapunov_switching, clipped_lqr, skyhook).
RunResult run_controller(const std::string& name, const Scenario& sc, const Settings& s);

/// A run's controls averaged over the open-loop grid (a warm start).
Mat average_controls(const RunResult& r, Eigen::Index m, Eigen::Index N, double h_ol);

/// Solves the open-loop problem (warm start: the cheapest of the centre of the
/// box, passive u = 1 and the given runs' averaged controls) and replays the
/// optimum through the engine.
RunResult run_open_loop_optimal(const Scenario& sc, const Settings& s, const std::vector<const RunResult*>& warm_starts);

/// All selected controllers on one scenario; the open-loop optimum last (it
/// warm-starts from the others).
std::vector<RunResult> run_scenario(const std::string& scenario, const std::vector<std::string>& controllers,
                                    const Settings& s);

const RunResult* find(const std::vector<RunResult>& runs, const std::string& scenario, const std::string& c);

/// J / J_open_loop_optimal (NaN when the optimum was not run).
double normalised(const std::vector<RunResult>& runs, const RunResult& r);

/// Metrics for --json: J, J_normalised, update times; open-loop details.
Run to_run(const std::vector<RunResult>& runs, const RunResult& r);

/// t, s, v, V1..Vn, dV1..dVn, u1..um, J, w_mid, w_load.
void write_csv(const std::string& path, const Scenario& sc, const RunResult& r, int stride);

/// Table 5.14 beside the thesis (normalised by the open-loop optimum).
void print_table_5_14(std::ostream& os, const std::vector<RunResult>& runs, const std::vector<std::string>& scen,
                      const Settings& s);

/// The full report on stdout.
void print_report(std::ostream& os, const std::vector<RunResult>& runs, const std::vector<std::string>& scen,
                  const Settings& s);

/// Sensitivity of the adaptive law to h and alpha (normalised by the
/// scenario's open-loop optimum when it was run, else by passive).
struct SweepPoint {
  std::string scenario;
  double h, alpha, u0, J, J_normalised;
  std::string normaliser;
};

std::vector<SweepPoint> sweep(const std::vector<std::string>& scen, const std::vector<RunResult>& runs,
                              const Settings& s, const std::vector<double>& hs, const std::vector<double>& alphas,
                              const std::vector<double>& u0s);

void print_sweep(std::ostream& os, const std::vector<SweepPoint>& pts, const std::vector<std::string>& scen,
                 const std::vector<double>& hs, const std::vector<double>& alphas, const std::vector<double>& u0s);

}  // namespace beam
}  // namespace adastab_examples
