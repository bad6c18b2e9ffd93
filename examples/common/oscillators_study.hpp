// examples/common/oscillators_study.hpp -- the damaged-oscillators study of
// thesis Sec. 5.4 (Table 5.15, Eqs. (5.95)-(5.104)) on the sampled-data engine:
// the scenario, the two controllers, the metrics, the side-by-side report and
// the CSV/JSON output. Used by examples/damaged_oscillators.cpp and by
// tests/examples/test_damaged_oscillators_example.cpp; the bodies are compiled
// once in oscillators_study.cpp (the adastab_studies library).
//
// Scenario `stiffness_loss`: k3 = 30 N/m drops to k3' = 0.3 N/m at Ts = 30 s
// and the state is reset to x0 there (docs/interpretations.md#state-reset-at-damage); T_end = 60 s.
// The plant is a simulate::LinearPlant advanced exactly (matrix
// exponentials); the damage is one engine Event (parameter change + reset),
// which splits the sample that contains Ts. Costs J = int x'Qx + u'Ru
// (Eq. (5.100), Q = I, R = 1) are the engine's exact integrals; J_before over
// [0, Ts], J_after over [Ts, T_end] (or to the stop time of a stopped run).
//
// Controllers (the library convention u = -K x):
//  * policy_iteration: PolicyIteration(B, Q, R, K0 = [0 0 0 4]) (the thesis'
//    [0 0 0 -4] in u = K x), N measurements dt = h / N apart (h = 1.65 s,
//    N = 10), thresholds as plants::DamagedOscillators::policy_iteration_options()
//    (relative eps_stop = 1e-3, eps_start = 0.05, docs/interpretations.md#measurement-times to #excitation-guard).
//    It is fed the engine's exact running cost of each sample (note 11).
//  * lqr: u = -K x with the CARE gain of the undamaged plant (k3 = 30).
// Both are sampled every dt / substeps (default 1.65 ms) with zero-order hold:
// the thesis' laws are continuous, so the sample time is kept small; the
// continuous-law reference of the LQR row (plants::DamagedOscillators::
// fixed_gain_costs) is printed beside it.
//
// Detection: the first change detection of the policy iteration at or after
// Ts (status().change_detections increments; a non-positive-definite value
// function while holding counts, see docs/controllers_policy_iteration.md);
// detection_time_s = that update time - Ts.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <memory>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "adastab/plants/damaged_oscillators.hpp"
#include "adastab/simulate/loop.hpp"
#include "study_output.hpp"

namespace adastab_examples {
namespace oscillators {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using RowVec = Eigen::RowVectorXd;

const std::vector<std::string>& scenario_names();
const std::vector<std::string>& controller_names();

/// The study's parameters (defaults: the thesis' Sec. 5.4).
struct Settings {
  double h = 1.65;                    ///< adaptation period h = N dt [s]
  int measurements = 10;              ///< N regression rows per interval
  int substeps = 100;                 ///< controller samples per measurement spacing dt
  double Ts = 30, T_end = 60;         ///< damage time, end [s]
  double k3 = 30, k3_damaged = 0.3;   ///< [N/m]
  double eps_stop = 1e-3, eps_start = 0.05;
  bool held_restart = false;          ///< restart from the held policy instead of K0
  bool reset_state = true;            ///< reset x to x0 at Ts (the thesis)
  double divergence_threshold = 1e6;  ///< ||x||_inf that stops a run [m, m/s]
  int csv_stride = 10;                ///< write every csv_stride-th sample

  double dt() const { return h / measurements; }
  /// The scenario of Table 5.15 (the thesis' figures apply).
  bool thesis_scenario() const { return Ts == 30 && T_end == 60 && k3 == 30 && k3_damaged == 0.3 && reset_state; }
  double sample_time() const { return dt() / substeps; }

  /// @throws UsageError naming the option.
  void validate() const;

  adastab::plants::OscillatorParameters<double> plant_parameters() const;

  /// --fault: the specifications as given and the schedule parsed from them
  /// (docs/faults.md); every run of the study injects them.
  std::vector<std::string> fault_specs;
  adastab::simulate::FaultSchedule<double> faults;

  nlohmann::json to_json() const;
};

/// One event of the policy iteration: a new gain or a detection.
struct GainEvent {
  double t = 0;
  std::string outcome;     ///< IntervalOutcome name
  RowVec K;                ///< gain in force after the event (u = -K x)
  double error_nominal = 0;  ///< ||K - K*(k3)|| / ||K*(k3)||
  double error_damaged = 0;  ///< ||K - K*(k3')|| / ||K*(k3')||
};

struct RunResult {
  std::string scenario = "stiffness_loss";
  std::string controller;
  adastab::simulate::SimulationResult<double> sim;
  Mat gain_history;                 ///< rows: samples of sim.record, cols: K (gain active after the update)
  Vec stiffness;                    ///< k3 in force at each recorded sample
  std::vector<GainEvent> events;    ///< policy iteration: gain changes and detections
  double J_before = std::numeric_limits<double>::quiet_NaN();
  double J_after = std::numeric_limits<double>::quiet_NaN();
  double detection_at_s = std::numeric_limits<double>::quiet_NaN();
  double converged_before_s = std::numeric_limits<double>::quiet_NaN();  ///< first convergence before Ts
  double converged_after_s = std::numeric_limits<double>::quiet_NaN();   ///< first convergence after Ts
  RowVec gain_at_damage;            ///< gain in force just before Ts
  RowVec final_gain;
  double error_nominal_at_damage = std::numeric_limits<double>::quiet_NaN();
  double error_damaged_final = std::numeric_limits<double>::quiet_NaN();
  double abscissa_after = std::numeric_limits<double>::quiet_NaN();  ///< max Re eig(A(k3') - B K_final)
  double final_state_norm = std::numeric_limits<double>::quiet_NaN();
  double growth_after = std::numeric_limits<double>::quiet_NaN();    ///< max ||x|| on the last 5 s / ||x0||
  double J_before_continuous = std::numeric_limits<double>::quiet_NaN();  ///< lqr: continuous-law reference
  double J_after_continuous = std::numeric_limits<double>::quiet_NaN();
  long long policy_updates = 0, change_detections = 0, rejected_intervals = 0;
  std::string status = "ok";
  std::string note;

  double Ts = 0;  ///< damage time
  double detection_time_s() const { return detection_at_s - Ts; }
};

double relative_error(const RowVec& K, const Mat& Kref);
double spectral_abscissa(const Mat& A);

/// Simulates one controller on the stiffness_loss scenario.
/// @throws UsageError (unknown controller), adastab::InvalidArgument (settings).
RunResult run(const std::string& controller, const Settings& s);

/// Metrics for --json (names fixed by the issue: J_before, J_after,
/// detection_time_s, update_time_mean_us, update_time_max_us; the rest extra).
Run to_run(const RunResult& r);

/// t, q1, q2, v1, v2, u, k3, J (cumulative), J_x, E_u, K1..K4, fallback.
void write_csv(const std::string& path, const RunResult& r, int stride);

/// The policy-iteration events: t, outcome, K1..K4, errors.
void write_gains_csv(const std::string& path, const RunResult& r);

std::string gain_string(const RowVec& K);

/// The human-readable report: the thesis' figures beside the measured ones.
void print_report(std::ostream& os, const std::vector<RunResult>& runs, const Settings& s);

}  // namespace oscillators
}  // namespace adastab_examples
