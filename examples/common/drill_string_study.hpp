// examples/common/drill_string_study.hpp -- the drill-string study of thesis
// Sec. 5.1 (Table 5.1, Eqs. (5.1)-(5.32)) on the sampled-data engine: the
// scenarios, the controllers, the metrics, the side-by-side report, the CSV and
// JSON output and the spectral sweep of Figs. 5.15-5.16. Used by
// examples/drill_string.cpp and tests/examples/test_drill_string_example.cpp;
// the bodies are compiled once in drill_string_study.cpp (adastab_studies).
//
// Plant wiring (docs/plant_drill_string.md, "Wiring into the simulation
// engine"): a simulate::NonlinearPlant (CVODE BDF with the analytic Jacobian)
// integrates the error dynamics eps' = A eps + B u_eps + Bz z(t, eps) (Eq.
// (5.16), exact, not linearised) between samples. The engine's disturbance
// input is the friction noise, sampled by plant.noise(t_k) and zero-order held
// (so an implicit step never sees the next period's value at its right end);
// the friction phase is a frozen copy of the plant (frozen_at(0)), swapped for
// frozen_at(t_s) by a parameter-change event at each switch instant t_s
// (switched_friction: 1 s). The controllers measure the full error state and
// the friction disturbance z_j(t_k) (Eq. (5.19)); saturation clips the
// ABSOLUTE voltage u_d + u_eps to [-200, 200] V (docs/interpretations.md#lqg-and-drill-string-misprints).
//
// Metrics (the engine's exact integrals, metrics.hpp):
//   J_x = int eps' Q eps dt, Q = blkdiag(I_8, 0) (Eqs. (5.26), (5.28));
//   E_u = int (u_d + u_eps)^2 / R_DC dt (Eq. (5.27), absolute voltage);
//   update_time_mean_us / update_time_max_us: the controller's update();
// and, to judge "settles" / "fails to settle" (the thesis' words):
//   settling_time_s    the last sampling instant at which max_i<8 |eps_i|
//                      exceeded settle_tolerance (1e-2 rad, rad/s); NaN when
//                      the last sample still exceeds it;
//   J_x_tail           J_x(T) - J_x(T - tail_window) (0 once settled);
//   peak_to_peak_eps_phi0_rad / _phi3_rad over the tail window (Fig. 5.11);
//   max_abs_eps_phi0_rad (Fig. 5.14); J_x_at_switch (switched_friction).
//
// Controllers (settings of Sec. 5.1, thesis_design()):
//   ar_lqr_finite    control::ArLqrFinite (Algorithm 3.3), n_max = 3, S = 220,
//                    S_min = 40, h = 0.005 s, i_T = 300, Q, R of Eq. (5.28);
//   ar_lqr_infinite  control::ArLqrInfinite (Algorithm 3.4, extra row), same
//                    identifier, beta = 0.99;
//   lqg              baseline::Lqg (Algorithm 5.1): steady-state Kalman filter
//                    of y = eps + v (C = I), process noise through Bzd with
//                    W = 1 per channel, V = 5.5 I (Eq. (5.29)), LQR gain of the
//                    DARE with Q, R per sample (Eqs. (5.24)-(5.25)); it does
//                    not use the measured friction (Eq. (5.23)). The
//                    simulated measurement is noise-free (the thesis adds no
//                    sensor noise; V is a tuning parameter);
//   lqr              the LQG's own gain on the measured error state (no
//                    filter): separates the regulator from the estimator;
//                    not a thesis row;
//   constant_voltage u = u_d (u_eps = 0): the uncontrolled reference, not a
//                    thesis row (docs/plant_drill_string.md, caveat of item 1).
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "adastab/control/adaptive_controller.hpp"
#include "adastab/identify/sliding_ar_identifier.hpp"
#include "adastab/plants/drill_string.hpp"
#include "adastab/simulate/loop.hpp"
#include "study_output.hpp"

namespace adastab_examples {
namespace drill {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using DsPlant = adastab::plants::DrillStringPlant<double>;
using Controller = adastab::AdaptiveController<double>;

const std::vector<std::string>& scenario_names();
/// The thesis' controllers first; constant_voltage is the uncontrolled reference.
const std::vector<std::string>& controller_names();

std::string join(const std::vector<std::string>& v);

/// Error-state names (eps = x - x_d, Eq. (5.15)), in state order.
const std::vector<std::string>& state_names();

/// The study's parameters (defaults: the thesis' Sec. 5.1).
struct Settings {
  double h = 0.005;        ///< sampling period [s]
  int S = 220;             ///< identifier window (capacity)
  int S_min = 40;          ///< samples before the first AR model
  int n_max = 3;           ///< highest AR order
  int horizon = 300;       ///< i_T of the finite-horizon AR-LQR
  double beta = 0.99;      ///< infinite-horizon AR-LQR shift threshold
  double duration = 0;     ///< simulated horizon [s]; 0 = the scenario's (8 s, 9 s switched)
  /// CVODE tolerances. Tighter than the engine's defaults (1e-8 / 1e-10): with
  /// those the breakaway from the initial stick phase lands slightly off and
  /// J_x is 1e-4 too high (measured against RK4 with 5e-7 s steps, which
  /// these tolerances match to 1e-9; docs/reproduction_drill_string.md).
  double rtol = 1e-10;
  double atol = 1e-12;
  /// Standard deviation of a Gaussian sensor noise on the measured friction
  /// z [N m]. Default 1e-6 N m (5e-9 of the 206 N m friction): physically
  /// negligible, but it keeps the AR regression of a decayed, noise-free
  /// friction signal well posed. With 0 (exact measurement, the thesis'
  /// assumption) the identified model of the decayed single_friction signal
  /// turns unstable near t = 5.6 s and the finite-horizon AR-LQR control goes
  /// bang-bang; whether and when depends on 1e-10-level integration details
  /// (docs/reproduction_drill_string.md).
  double z_noise_std = 1e-6;
  double divergence_threshold = 1e5;  ///< ||eps||_inf that stops a run
  double settle_tolerance = 1e-2;     ///< max |eps_i|, i < 8, counted as settled
  double tail_window = 2.0;           ///< window of J_x_tail and the peak-to-peak [s]
  std::uint64_t noise_seed = 1;
  /// Hold time of the friction noise [s]: a new value every noise_hold (an
  /// integer multiple of h, so that its jumps fall on sampling instants);
  /// 0 = h (the scenario's 5 ms at the thesis' h).
  double noise_hold = 0;
  int csv_stride = 1;
  bool show_progress = true;
  /// false (default): the absolute voltage u_d + u_eps is clipped to [-200, 200] V
  /// (docs/interpretations.md#lqg-and-drill-string-misprints); true: u_eps itself is clipped to [-200, 200] V.
  bool limits_on_error = false;
  /// switched_friction's printed data, overridable for the diagnosis of the
  /// LQG after the switch (docs/reproduction_drill_string.md): the second
  /// stage's Stribeck steepness c_v (Table 5.3: 0.05 s/rad), its static
  /// friction T_B (310.5518 N m), the switch time (1 s); NaN = as printed.
  double c_v2 = std::numeric_limits<double>::quiet_NaN();
  double T_B2 = std::numeric_limits<double>::quiet_NaN();
  double switch_time = std::numeric_limits<double>::quiet_NaN();
  /// LQG covariances of Eq. (5.29): V = lqg_V I_9, W = lqg_W (thesis 5.5, 1).
  double lqg_V = 5.5;
  double lqg_W = 1;
  // spectral sweep (Figs. 5.15-5.16)
  int sweep_points = 30;
  double sweep_f_min = 0.1, sweep_f_max = 20;
  double sweep_amplitude = 1;  ///< [N m]
  double sweep_settle_min = 5;  ///< settling time before the amplitude window, at least [s]

  /// @throws UsageError naming the option.
  void validate() const;

  adastab::identify::SlidingArOptions<double> identifier() const;

  adastab::plants::SpectralSweep<double> sweep() const;

  /// --fault: the specifications as given and the schedule parsed from them
  /// (docs/faults.md); every run of the study injects them.
  std::vector<std::string> fault_specs;
  adastab::simulate::FaultSchedule<double> faults;

  nlohmann::json to_json() const;
};

/// The scenario by name with the study's duration and seed.
/// @throws UsageError for an unknown name.
adastab::plants::DrillStringScenario<double> make_scenario(const std::string& name, const Settings& s);

/// Limits of the controller output u_eps: the absolute voltage u_d + u_eps in
/// [u_min, u_max] (docs/interpretations.md#lqg-and-drill-string-misprints, default), or u_eps itself in
/// [u_min, u_max] (Settings::limits_on_error, the other reading).
Vec control_lower(const DsPlant& p, const Settings& s);
Vec control_upper(const DsPlant& p, const Settings& s);

/// Builds a controller by name for this plant. @throws UsageError (unknown
/// name), adastab::InvalidArgument (from the designs).
std::unique_ptr<Controller> make_controller(const std::string& name, const DsPlant& plant, const Settings& s);

/// One (scenario, controller) run.
struct RunResult {
  std::string scenario, controller;
  double u_d = 0;                      ///< operating voltage [V]
  double switch_time = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::string> disturbance_names;
  adastab::simulate::SimulationResult<double> sim;
  Mat z;                               ///< measured friction disturbance z(t_k) per row (Eq. (5.19))
  /// 1 when the controller's saturation clipped u at the recorded instant
  /// (the last row repeats the last update). The identification diagnostics
  /// are in sim.diagnostics.
  Vec saturated;
  std::map<std::string, double> metrics;
  std::string status = "ok";           ///< "ok" or why the run stopped early
  double wall_time_s = 0;
  std::string notes;                   ///< the scenario's interpretation notes
};

/// The metrics of a finished (or stopped) run; see the header comment.
void compute_metrics(RunResult& r, const Settings& s);

/// Simulates one scenario under one controller (names as in scenario_names()
/// and controller_names()). Never throws for a run that fails numerically:
/// status says why and the partial record is kept.
/// @throws UsageError (unknown names), adastab::InvalidArgument (settings the
///   designs reject).
RunResult run(const std::string& scenario, const std::string& controller, const Settings& s);

/// The thesis' figure for (scenario, controller, metric), if it gives one.
std::optional<double> thesis(const std::string& scenario, const std::string& controller, const std::string& metric);

Run to_run(const RunResult& r);

/// CSV of one run: t, the nine error states, u_eps, u (absolute voltage), the
/// measured friction disturbance per channel (T_eps_<name>, Eq. (5.19)), the
/// friction noise per channel, J_x(t), E_u(t), fallback, saturated, and the
/// adaptive diagnostics columns (write_diagnostics_header: ar_order,
/// ar_order_1, rho_z, rho_cl, alpha, fallback_reason).
/// @throws UsageError when the file cannot be written.
void write_csv(const std::string& path, const RunResult& r, int stride);

/// The measured-vs-thesis report.
void print_report(std::ostream& os, const std::vector<RunResult>& runs, const Settings& s);

// ---------------------------------------------------------------------------
// Spectral sweep (Figs. 5.15-5.16).
// ---------------------------------------------------------------------------

/// Steady-state amplitudes of phi0..phi3, phi0'..phi3' at one frequency.
struct SweepPoint {
  double f = 0;
  std::string controller;
  Eigen::Matrix<double, 8, 1> amplitude = Eigen::Matrix<double, 8, 1>::Zero();
  std::string status = "ok";
  double update_time_mean_us = 0, update_time_max_us = 0;
};

/// One sweep run: the linear model (5.4) steered to the origin under a torque
/// amplitude sin(2 pi f t) at the bit (w_d = 0, no friction); the amplitudes
/// are least-squares sine fits over the measurement window.
SweepPoint run_sweep_point(double f, const std::string& controller, const Settings& s);

std::vector<SweepPoint> run_sweep(const std::vector<std::string>& controllers, const Settings& s,
                                  std::ostream* progress = nullptr);

const std::vector<std::string>& sweep_signal_names();

/// One point of a sweep of one printed datum (--sweep-parameter): the
/// switched_friction run of a controller with that datum changed.
struct ParameterSweepPoint {
  std::string parameter;  ///< c_v2 | T_B2 | switch_time | lqg_V | lqg_W
  double value = 0;
  RunResult run;
};

/// Names --sweep-parameter accepts.
const std::vector<std::string>& sweep_parameter_names();
/// Settings with `parameter` set to `value`. @throws UsageError (unknown name).
Settings with_parameter(const Settings& s, const std::string& parameter, double value);
/// switched_friction for each value and controller (progress on `progress`).
std::vector<ParameterSweepPoint> run_parameter_sweep(const std::string& parameter, const std::vector<double>& values,
                                                     const std::vector<std::string>& controllers, const Settings& s,
                                                     std::ostream* progress);
/// The table: value, J_x, E_u, the peak-to-peak angle errors of the last
/// tail_window seconds, settled, beside the thesis' LQG figures (J_x 90.28,
/// 0.4 / 0.7 rad).
void print_parameter_sweep_report(std::ostream& os, const std::vector<ParameterSweepPoint>& pts, const Settings& s);
/// Long format: parameter, value, controller, status, J_x, E_u, p2p phi0, p2p phi3, settling_after_switch_s.
void write_parameter_sweep_csv(const std::string& path, const std::vector<ParameterSweepPoint>& pts);

/// Long-format CSV: f_Hz, controller, amplitudes of phi0..phi3 [rad] and
/// phi0'..phi3' [rad/s].
void write_sweep_csv(const std::string& path, const std::vector<SweepPoint>& pts);

std::vector<Run> sweep_runs(const std::vector<SweepPoint>& pts);

/// Table of the sweep: per frequency the adaptive / LQG amplitude ratios of
/// phi1, phi1', phi3, phi3' (the signals of Figs. 5.15-5.16).
void print_sweep_report(std::ostream& os, const std::vector<SweepPoint>& pts, const Settings& s);

}  // namespace drill
}  // namespace adastab_examples
