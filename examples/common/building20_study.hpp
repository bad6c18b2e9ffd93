// examples/common/building20_study.hpp -- the 20-storey building study of
// thesis Sec. 5.2 (Tables 5.6-5.11, Figs. 5.29-5.36) with the finite-element
// reference model (RM) as the plant: the excitations, the controllers, the
// effort matching of Table 5.6, the criteria J1-J8 / J_x beside the thesis'
// tables, the CSV and JSON output. Used by examples/building20.cpp and
// tests/examples/test_building20_example.cpp. docs/reproduction_building20.md
// has the measured numbers. The bodies are compiled once in the adastab_studies
// library, over four translation units that build in parallel:
// building20_study_setup.cpp (settings, the building, the excitations),
// building20_study_controllers.cpp (the designs), building20_study_runs.cpp
// (simulation, effort matching) and building20_study_output.cpp (report, CSV).
//
// Plant and sensors (docs/plant_building20.md): plants::ActuatedFramePlant,
// the 2553-DOF frame + 120 hydraulic actuators (six per storey acting as one)
// advanced by Newmark with the actuators integrated exactly, 4 substeps per
// sample. 20 floor accelerometers (absolute accelerations) and one ground
// accelerometer, delayed by one sample (tau = h) in the loop; optional
// seeded Gaussian noise on the floor accelerometers (--noise).
//
// The simplified model (SM) the controllers are designed on: identified from
// the RM by Appendix A (plants::identify_building20_sm, default) or the
// thesis author's matrices (--sm wasilewski). Q = blkdiag(K/2, M/2, 0) of
// that SM (5.49); the metric J_x (5.58) uses the same Q.
//
// Controllers (names stable for scripts), all designed by the registry's
// factories (registry/factories.hpp) from one ControlProblem of the SM:
//   ar_lqr_infinite  Algorithm 3.4 on the SM (S = 750, n_max = 9, Q (5.49),
//                    R = 5e6 I (5.50), per-sample weights as (3.38)), fed
//                    the steady-state Kalman estimate of the SM state
//                    (Eqs. (5.45)-(5.48), one-sample delay) by
//                    control::EstimatedStateFeedback; the reference of
//                    every normalisation (Tables 5.8-5.11);
//   ar_lqr_finite    Algorithm 3.3, same identifier, filter and R; horizon
//                    i_T (thesis: about 5000 steps needed); an extra row;
//   lqg              baseline::Lqg (the registry's "lqg"): the same Kalman model,
//                    LQR of the exactly sampled cost (Q, rho I);
//   hinf             baseline::HinfController (the registry's "hinf"): the continuous
//                    generalised plant of (5.52)-(5.53), measurements [y; x_g''],
//                    sampled exactly at h;
//   uncontrolled     u = 0 (the actuators hold their zero stroke): the
//                    reference of "how much does control help"; not a
//                    thesis row.
// LQG and H-infinity R = rho I with rho chosen so that ||u||_2 equals the
// adaptive controller's on the RM (thesis Sec. 5.2, Table 5.6; tune::
// match_effort, bisection in log rho): first on the SM as the plant (cheap:
// exact ZOH steps), then refined on the RM starting from the SM's rho with a
// narrow bracket (--effort-match rm, default); --effort-match sm stops after
// the SM stage (the RM effort ratio actually achieved is reported);
// --effort-match thesis uses Table 5.6's R values as printed.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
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
#include "adastab/estimate/kalman.hpp"
#include "adastab/identify/sliding_ar_identifier.hpp"
#include "adastab/io/ground_motion.hpp"
#include "adastab/plants/building20.hpp"
#include "adastab/plants/building20_criteria.hpp"
#include "adastab/plants/building20_rm_plant.hpp"
#include "adastab/simulate/loop.hpp"
#include "adastab/simulate/plant.hpp"
#include "adastab/structures/benchmark20_frame.hpp"
#include "study_output.hpp"

namespace adastab_examples {
namespace building {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using Controller = adastab::AdaptiveController<double>;
using Sm = adastab::plants::Building20Model<double>;
namespace pl = adastab::plants;

const std::vector<std::string>& scenario_names();
/// The thesis' controllers (the adaptive one first: the reference), then the
/// uncontrolled building.
const std::vector<std::string>& controller_names();

std::string join(const std::vector<std::string>& v);

/// The project's data/ folder: ADASTAB_SOURCE_DIR/data when built in the
/// source tree, else ./data.
std::string default_data_dir();

/// The study's parameters (defaults: thesis Sec. 5.2).
struct Settings {
  double h = 0.01;          ///< sampling period [s]
  int S = 750;              ///< identifier window
  /// Samples before the first AR model. Not stated in the thesis
  /// (docs/interpretations.md#building-reference-model): 50 (0.5 s), well above the 2 n_max + 1 the
  /// identifier needs.
  int S_min = 50;
  int n_max = 9;            ///< highest AR order
  /// Target of the alpha shift (Algorithm 3.4 step 7: alpha = beta / rho(A_z)
  /// when rho >= beta, beta < 1). The thesis gives no value. 0.999: a
  /// periodic disturbance (rho = 1) then gets a discount horizon of ~500
  /// samples (5 s); with 0.99 (50 samples) the sine's J_x is 9.4x higher and
  /// LQG wins (docs/reproduction_building20.md, "beta"); the earthquakes
  /// change by < 0.2 %.
  double beta = 0.999;
  /// How alpha is realised: "cached" (rounded down onto the library's grid, 1 - alpha within 10 %,
  /// allocation-free, the library default) or "exact" (alpha = beta / rho,
  /// the 60-state DARE re-solved whenever alpha changes).
  std::string alpha_policy = "cached";
  /// "on": the identifier refines ill-conditioned least-squares windows
  /// against the window (corrected semi-normal equations, the library's
  /// default); "off": plain normal equations, the identifier before that
  /// refinement existed -- a diagnostic (docs/reproduction_building20.md,
  /// "Polyharmonic").
  std::string ar_refine = "on";
  /// Diagnostics of the adaptive law's information (docs/reproduction_building20.md):
  /// plant "rm" (the finite-element frame, the thesis' setting) or "sm" (the
  /// simplified model every controller is designed on: no model mismatch);
  /// state "estimate" (the AR controllers act on the Kalman estimate of the SM
  /// state, the thesis' setting) or "exact" (on the SM plant's own state and
  /// ground acceleration, without the one-sample delay; needs plant "sm").
  std::string plant = "rm";
  std::string state = "estimate";
  int horizon = 5000;       ///< i_T of ar_lqr_finite (thesis: ~5000 needed)
  /// ar_lqr_finite: plain LQR (3.29) while the identified model would grow by
  /// more than this over the horizon, rho(A_z)^(i_T - 1) (0: no limit, the
  /// literal Algorithm 3.3, which diverges under the earthquakes).
  double max_growth = 1e3;
  double r = 5e6;           ///< R = r I of the adaptive controllers (5.50)
  std::string sm = "identified";  ///< identified | wasilewski
  double duration = 0;      ///< 0 = the thesis' T_f per scenario
  std::string record;       ///< user record file (scenario "record")
  double noise = 0;         ///< floor accelerometer noise std [m/s^2]
  double ground_noise = 0;  ///< ground accelerometer noise std [m/s^2]
  std::uint64_t seed = 1;
  std::string effort_match = "rm";  ///< rm | sm | thesis
  double match_tolerance = 0.01;    ///< relative ||u||_2 tolerance of the match
  int substeps = 4;                 ///< Newmark substeps of the RM per sample
  /// H-infinity gamma bisection tolerance (hi/lo - 1). The controller is
  /// built at 1.05 gamma_opt, so 1e-3 on gamma_opt is ample (library default
  /// 1e-4; each synthesis of the 60-state problem costs seconds).
  double hinf_gamma_tolerance = 1e-3;
  double divergence_threshold = 1e3;  ///< ||x||_inf [m, m/s, MN] that stops a run
  int csv_stride = 1;
  std::string data_dir = default_data_dir();
  bool show_progress = true;

  /// @throws UsageError naming the option.
  void validate() const;

  adastab::identify::SlidingArOptions<double> identifier() const;

  /// --fault: the specifications as given and the schedule parsed from them
  /// (docs/faults.md); every run of the study injects them.
  std::vector<std::string> fault_specs;
  adastab::simulate::FaultSchedule<double> faults;

  nlohmann::json to_json() const;
};

namespace detail {
double nan();
double seconds_since(std::chrono::steady_clock::time_point t0);
}  // namespace detail

bool uses_estimator(const std::string& c);
bool effort_matched(const std::string& c);

// ---------------------------------------------------------------------------
// The building: RM, SM, criteria data (built once per process).
// ---------------------------------------------------------------------------
struct Building {
  adastab::structures::Benchmark20Frame rm;
  pl::ActuatedFrameModel rm_model;
  Sm sm;
  adastab::estimate::KalmanModel<double> kalman;
  Vec rm_frequencies;  ///< the RM's first ten natural frequencies [Hz]
  pl::Building20CriteriaData criteria_data;
  double identification_s = 0;  ///< wall time of the SM identification (0: loaded)
  double setup_s = 0;           ///< total setup wall time

  Building(const Building&) = delete;
  Building& operator=(const Building&) = delete;
  /// Builds the RM from data_dir, identifies (or loads) the SM, designs the
  /// Kalman model at h and collects the criteria data.
  explicit Building(const Settings& s);
  static adastab::structures::RayleighCoefficients<double> damping();
  pl::ActuatedFramePlant make_rm_plant(const Settings& s) const;
};

/// The excitation of a scenario ("record": the user's file, --record).
/// @throws UsageError (unknown name, no --record), adastab::InvalidArgument
///         (a bad record: the reader names the file and line).
adastab::io::SampledGroundMotion excitation(const std::string& scenario, const Building& b, const Settings& s);

/// Table 5.6's R_LQG / R_Hinf (the starting point of the match), or 5e6 / 2e8
/// for a user record.
double thesis_rho(const std::string& scenario, const std::string& controller);

/// Builds a controller designed on the SM. rho: the R multiplier of lqg /
/// hinf (ignored otherwise). @throws UsageError (unknown name), whatever the
/// designs throw (adastab::InvalidArgument, NumericalError).
std::unique_ptr<Controller> make_controller(const std::string& name, const Building& b, const Settings& s,
                                            double rho = 0);

/// One simulation of a controller on a plant.
struct Simulation {
  adastab::simulate::SimulationResult<double> sim;
  pl::Building20Criteria criteria;
  bool has_criteria = false;
  double wall_s = 0;     ///< the loop's wall time
  double design_s = 0;   ///< controller construction
  double peak_force_N = 0;
  /// AR controllers: RMS of the one-step prediction error of the identified
  /// model (the model after the update at t_k predicting the ground
  /// acceleration the controller receives at t_{k+1}) over the samples with a
  /// model, relative to the RMS of those samples; NaN otherwise.
  double prediction_error_relative = std::numeric_limits<double>::quiet_NaN();
  std::string status = "ok";
};

/// Runs one controller in the loop on `plant` (the RM or the SM's LinearPlant)
/// under the excitation. Never throws for a run that fails numerically.
Simulation simulate_on(adastab::simulate::Plant<double>& plant, Controller& c, const Building& b, const Settings& s,
                       const adastab::io::SampledGroundMotion& xg, const std::string& label, bool progress);

/// Effort matching of one comparator (see the header comment).
struct EffortMatch {
  std::string mode;          ///< rm | sm | thesis
  double target = 0;         ///< ||u||_2 of the adaptive controller on the RM
  double rho_thesis = 0;     ///< Table 5.6
  double rho_sm = 0;         ///< after the SM stage
  double rho = 0;            ///< used in the reported RM run
  double effort_sm = 0;      ///< ||u||_2 on the SM at rho_sm
  int sm_evaluations = 0, rm_evaluations = 0;
  bool converged = false;    ///< the final stage met the tolerance
  double time_s = 0;         ///< wall time of the whole match (SM + RM stages)
  std::string note;
};

/// One (scenario, controller) result on the RM.
struct RunResult {
  std::string scenario, controller;
  Simulation run;
  std::optional<EffortMatch> match;
  std::map<std::string, double> metrics;
  std::string status = "ok";
  double wall_time_s = 0;  ///< everything for this row (design, matching, final run)
};

void fill_metrics(RunResult& r, double steps);

/// The design + RM run of one controller at rho.
Simulation rm_run(const std::string& controller, const Building& b, const Settings& s,
                  const adastab::io::SampledGroundMotion& xg, const std::string& label, double rho);

/// ||u||_2 of a comparator at rho with the SM's LinearPlant as the plant.
double sm_effort(const std::string& controller, const Building& b, const Settings& s,
                 const adastab::io::SampledGroundMotion& xg, double rho);

/// Matches a comparator's ||u||_2 to `target` and runs it on the RM (the
/// returned run is the RM run at the rho used). Never throws for a failed
/// match: the best point found is used and the note says why.
/// rho_start > 0 replaces Table 5.6's value as the first point of the search.
RunResult matched_run(const std::string& scenario, const std::string& controller, const Building& b,
                      const Settings& s, const adastab::io::SampledGroundMotion& xg, double target,
                      double rho_start = 0);

/// Every selected controller for one scenario. The adaptive controller
/// (ar_lqr_infinite) always runs when a comparator is selected: it is the
/// effort target and the normalisation reference.
std::vector<RunResult> run_scenario(const std::string& scenario, const std::vector<std::string>& controllers,
                                    const Building& b, const Settings& s);

Run to_run(const RunResult& r);

// ---------------------------------------------------------------------------
// Report, CSV.
// ---------------------------------------------------------------------------

/// The thesis' normalised value of a table row (0..9 = J1..J8, J_x, Avg) for
/// ar_lqr_infinite / lqg / hinf; nullopt otherwise.
std::optional<double> thesis_value(const std::string& scenario, const std::string& controller, int row);

void print_scenario_report(std::ostream& os, const std::vector<RunResult>& runs, const Settings& s);

/// CSV of one run (stride k): t, x_g'', 10th-floor deflection q10 and absolute
/// acceleration a10, roof deflection and acceleration, J_x(t), the
/// cumulative ||u||_2^2(t), max |f_a| over the storeys [N], and u1..u20.
/// @throws UsageError when the file cannot be written.
void write_csv(const std::string& path, const RunResult& r, int stride, double force_unit = 1e6);

}  // namespace building
}  // namespace adastab_examples
