// examples/common/building20_study.hpp -- the 20-storey building study of
// thesis Sec. 5.2 (Tables 5.6-5.11, Figs. 5.29-5.36) with the finite-element
// reference model (RM) as the plant: the excitations, the controllers, the
// effort matching of Table 5.6, the criteria J1-J8 / J_x beside the thesis'
// tables, the CSV and JSON output. Used by examples/building20.cpp and
// tests/examples/test_building20_example.cpp. docs/reproduction_building20.md
// has the measured numbers.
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
// Controllers (names stable for scripts):
//   ar_lqr_infinite  Algorithm 3.4 on the SM (S = 750, n_max = 9, Q (5.49),
//                    R = 5e6 I (5.50), per-sample weights as (3.38)), fed
//                    the steady-state Kalman estimate of the SM state
//                    (Eqs. (5.45)-(5.48), one-sample delay) by
//                    control::EstimatedStateFeedback; the reference of
//                    every normalisation (Tables 5.8-5.11);
//   ar_lqr_finite    Algorithm 3.3, same identifier, filter and R; horizon
//                    i_T (thesis: about 5000 steps needed); an extra row;
//   lqg              baseline::Lqg (as the registry's "lqg"): the same Kalman model,
//                    LQR of the exactly sampled cost (Q, rho I);
//   hinf             baseline::HinfController (as the registry's "hinf"): the continuous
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

// The designs are constructed directly rather than through
// baseline::default_registry(): the registry instantiates every controller
// of the library (open-loop optimal with NLopt, ...) and made this
// translation unit take 7.5 min to compile on the shared machine. The
// lqg / hinf constructions below are the registry's own ("lqg": zoh +
// zoh_cost; "hinf": the measured-disturbance generalised plant).
#include "adastab/baseline/hinf.hpp"
#include "adastab/baseline/lqg.hpp"
#include "adastab/control/ar_lqr_finite.hpp"
#include "adastab/control/ar_lqr_infinite.hpp"
#include "adastab/discretize/zoh.hpp"
#include "adastab/estimate/kalman.hpp"
#include "adastab/io/ground_motion.hpp"
#include "adastab/plants/building20.hpp"
#include "adastab/plants/building20_criteria.hpp"
#include "adastab/plants/building20_identification.hpp"
#include "adastab/plants/building20_rm_plant.hpp"
#include "adastab/simulate/function_controller.hpp"
#include "adastab/simulate/loop.hpp"
#include "adastab/tune/effort_matching.hpp"
#include "study_output.hpp"

#include "adastab/control/estimated_state_feedback.hpp"

namespace adastab_examples {
namespace building {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using Controller = adastab::AdaptiveController<double>;
using Sm = adastab::plants::Building20Model<double>;
namespace pl = adastab::plants;

inline const std::vector<std::string>& scenario_names() {
  static const std::vector<std::string> v{"el_centro", "kobe", "sine", "polyharmonic"};
  return v;
}
/// The thesis' controllers (the adaptive one first: the reference), then the
/// uncontrolled building.
inline const std::vector<std::string>& controller_names() {
  static const std::vector<std::string> v{"ar_lqr_infinite", "ar_lqr_finite", "lqg", "hinf", "uncontrolled"};
  return v;
}

inline std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

/// The project's data/ folder: ADASTAB_SOURCE_DIR/data when built in the
/// source tree, else ./data.
inline std::string default_data_dir() {
#ifdef ADASTAB_SOURCE_DIR
  const std::string d = std::string(ADASTAB_SOURCE_DIR) + "/data";
  if (std::filesystem::exists(d + "/benchmark20")) return d;
#endif
  return "data";
}

/// The study's parameters (defaults: thesis Sec. 5.2).
struct Settings {
  double h = 0.01;          ///< sampling period [s]
  int S = 750;              ///< identifier window
  /// Samples before the first AR model. Not stated in the thesis
  /// (thesis-notes 16): 50 (0.5 s), well above the 2 n_max + 1 the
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
  void validate() const {
    if (!(std::isfinite(h) && h > 0)) throw UsageError("--h must be finite and > 0 (got " + fmt(h) + ")");
    if (n_max < 1) throw UsageError("--n-max must be >= 1 (got " + std::to_string(n_max) + ")");
    if (S < n_max + 1)
      throw UsageError("--S must be >= n_max + 1 = " + std::to_string(n_max + 1) + " (got " + std::to_string(S) + ")");
    if (S_min < 2 * n_max + 1)
      throw UsageError("--S-min must be >= 2 n_max + 1 = " + std::to_string(2 * n_max + 1) + " (got " +
                       std::to_string(S_min) + ")");
    if (S_min > S) throw UsageError("--S-min (" + std::to_string(S_min) + ") must be <= --S (" + std::to_string(S) + ")");
    if (!(std::isfinite(beta) && beta > 0 && beta < 1)) throw UsageError("--alpha (beta) must be in (0, 1) (got " + fmt(beta) + ")");
    if (alpha_policy != "cached" && alpha_policy != "exact")
      throw UsageError("--alpha-policy must be cached or exact (got '" + alpha_policy + "')");
    if (horizon < 1) throw UsageError("--horizon must be >= 1 (got " + std::to_string(horizon) + ")");
    if (!(max_growth == 0 || (std::isfinite(max_growth) && max_growth > 1)))
      throw UsageError("--max-growth must be 0 (no limit) or > 1 (got " + fmt(max_growth) + ")");
    if (!(std::isfinite(r) && r > 0)) throw UsageError("--R must be finite and > 0 (got " + fmt(r) + ")");
    if (sm != "identified" && sm != "wasilewski")
      throw UsageError("--sm must be 'identified' or 'wasilewski' (got '" + sm + "')");
    if (!(std::isfinite(duration) && duration >= 0))
      throw UsageError("--duration must be finite and >= 0 (0: the thesis' T_f; got " + fmt(duration) + ")");
    if (duration > 0 && duration < 2 * h) throw UsageError("--duration must be at least two samples 2 h");
    if (!(std::isfinite(noise) && noise >= 0)) throw UsageError("--noise must be finite and >= 0 (got " + fmt(noise) + ")");
    if (!(std::isfinite(ground_noise) && ground_noise >= 0))
      throw UsageError("--ground-noise must be finite and >= 0 (got " + fmt(ground_noise) + ")");
    if (effort_match != "rm" && effort_match != "sm" && effort_match != "thesis")
      throw UsageError("--effort-match must be rm, sm or thesis (got '" + effort_match + "')");
    if (!(std::isfinite(match_tolerance) && match_tolerance > 0 && match_tolerance < 1))
      throw UsageError("--match-tolerance must be in (0, 1) (got " + fmt(match_tolerance) + ")");
    if (substeps < 1) throw UsageError("--substeps must be >= 1");
    if (!(divergence_threshold > 0)) throw UsageError("--divergence-threshold must be > 0");
    if (csv_stride < 1) throw UsageError("--csv-stride must be >= 1 (got " + std::to_string(csv_stride) + ")");
    namespace fs = std::filesystem;
    if (!fs::exists(fs::path(data_dir) / "benchmark20") || !fs::exists(fs::path(data_dir) / "earthquakes"))
      throw UsageError("--data-dir '" + data_dir + "' has no benchmark20/ and earthquakes/ folders");
  }

  adastab::identify::SlidingArOptions<double> identifier() const {
    adastab::identify::SlidingArOptions<double> o;
    o.capacity = S;
    o.min_samples = S_min;
    o.n_max = n_max;
    return o;
  }

  nlohmann::json to_json() const {
    return {{"h", h},         {"S", S},
            {"S_min", S_min}, {"n_max", n_max},
            {"beta", beta},   {"alpha_policy", alpha_policy}, {"i_T", horizon}, {"max_growth", max_growth},
            {"R", r},         {"sm", sm},
            {"duration", duration}, {"record", record},
            {"noise", noise}, {"ground_noise", ground_noise},
            {"seed", seed},   {"effort_match", effort_match},
            {"match_tolerance", match_tolerance}, {"substeps", substeps},
            {"hinf_gamma_tolerance", hinf_gamma_tolerance},
            {"sensor_delay_s", h}, {"Q", "blkdiag(K/2, M/2, 0) of the SM (5.49)"},
            {"kalman", "W = 1e-6 I60, V = I20, G = I60 (5.48)"}};
  }
};

// ---------------------------------------------------------------------------
// Output feedback for the state-feedback AR-LQR: the steady-state Kalman
// estimate of the SM state (Eq. (5.46), one-sample delay).
// ---------------------------------------------------------------------------
namespace detail {

inline std::unique_ptr<Controller> estimated(std::unique_ptr<Controller> inner,
                                             const adastab::estimate::KalmanModel<double>& model) {
  adastab::control::EstimatedStateFeedbackOptions<double> o;
  o.kalman.delay = adastab::estimate::MeasurementDelay::OneSample;
  return std::make_unique<adastab::control::EstimatedStateFeedback<double>>(std::move(inner), model, o);
}

inline double nan() { return std::numeric_limits<double>::quiet_NaN(); }
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace detail

inline bool uses_estimator(const std::string& c) { return c == "ar_lqr_infinite" || c == "ar_lqr_finite"; }
inline bool effort_matched(const std::string& c) { return c == "lqg" || c == "hinf"; }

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
  explicit Building(const Settings& s)
      : rm(adastab::structures::build_benchmark20_frame(s.data_dir + "/benchmark20")),
        rm_model(pl::building20_rm_model(rm, damping())) {
    const auto t0 = std::chrono::steady_clock::now();
    if (s.sm == "wasilewski") {
      sm = pl::load_wasilewski_sm(s.data_dir + "/benchmark20/wasilewski_20dof_model");
    } else {
      const auto t1 = std::chrono::steady_clock::now();
      sm = pl::identify_building20_sm(rm_model).model();
      identification_s = detail::seconds_since(t1);
    }
    kalman = sm.kalman_model(s.h);
    rm_frequencies = pl::rm_natural_frequencies(rm, 10);
    criteria_data.storey_heights = rm.storey_heights;
    criteria_data.floor_masses = pl::rm_floor_masses(rm);
    criteria_data.actuator_capacity = sm.actuator.capacity;
    setup_s = detail::seconds_since(t0);
  }
  static adastab::structures::RayleighCoefficients<double> damping() {
    return adastab::structures::RayleighCoefficients<double>::thesis();
  }
  pl::ActuatedFramePlant make_rm_plant(const Settings& s) const {
    pl::ActuatedFramePlantOptions o;
    o.substeps = s.substeps;
    o.force_unit = sm.force_unit;
    return pl::ActuatedFramePlant(rm_model, sm.actuator, o);
  }
};

/// The excitation of a scenario ("record": the user's file, --record).
/// @throws UsageError (unknown name, no --record), adastab::InvalidArgument
///         (a bad record: the reader names the file and line).
inline adastab::io::SampledGroundMotion excitation(const std::string& scenario, const Building& b, const Settings& s) {
  if (scenario == "record") {
    if (s.record.empty()) throw UsageError("scenario 'record' needs --record FILE");
    return adastab::io::load_ground_motion(s.record, s.h, s.duration);
  }
  if (std::find(scenario_names().begin(), scenario_names().end(), scenario) == scenario_names().end())
    throw UsageError("unknown scenario '" + scenario + "' (known: " + join(scenario_names()) + ", record)");
  return pl::building20_excitation(scenario, s.data_dir + "/earthquakes", b.rm_frequencies, s.h, s.duration);
}

/// Table 5.6's R_LQG / R_Hinf (the starting point of the match), or 5e6 / 2e8
/// for a user record.
inline double thesis_rho(const std::string& scenario, const std::string& controller) {
  for (const auto& t : pl::thesis_criteria_tables())
    if (scenario == t.scenario) return controller == "hinf" ? t.R_hinf : t.R_lqg;
  return controller == "hinf" ? 2e8 : 5e6;
}

/// Builds a controller designed on the SM. rho: the R multiplier of lqg /
/// hinf (ignored otherwise). @throws UsageError (unknown name), whatever the
/// designs throw (adastab::InvalidArgument, NumericalError).
inline std::unique_ptr<Controller> make_controller(const std::string& name, const Building& b, const Settings& s,
                                                   double rho = 0) {
  const Sm& sm = b.sm;
  const Eigen::Index m = sm.floors();
  if (name == "uncontrolled")
    return std::make_unique<adastab::simulate::FunctionController<double>>(
        0, m, [](const adastab::ControllerInput<double>&, Eigen::Ref<Vec> u) { u.setZero(); }, 0, 0, 0,
        "Uncontrolled");
  const Mat A = sm.A(), B = sm.B(), Bz = sm.Bz(), Q = sm.energy_weight();
  if (name == "ar_lqr_infinite") {
    adastab::control::ArLqrInfiniteOptions<double> o;
    o.identifier = {s.identifier()};
    o.beta = s.beta;
    o.alpha_policy = s.alpha_policy == "exact" ? adastab::control::AlphaPolicy::Exact
                                               : adastab::control::AlphaPolicy::Cached;
    return detail::estimated(
        std::make_unique<adastab::control::ArLqrInfinite<double>>(A, B, Bz, s.h, Q, sm.control_weight(s.r), o),
        b.kalman);
  }
  if (name == "ar_lqr_finite") {
    adastab::control::ArLqrFiniteOptions<double> o;
    o.identifier = {s.identifier()};
    o.horizon = s.horizon;
    if (s.max_growth > 0) o.max_disturbance_growth = s.max_growth;
    return detail::estimated(
        std::make_unique<adastab::control::ArLqrFinite<double>>(A, B, Bz, s.h, Q, sm.control_weight(s.r), o),
        b.kalman);
  }
  if (!(rho > 0)) throw UsageError("controller '" + name + "' needs an R multiplier > 0");
  const Mat R = rho * Mat::Identity(m, m);
  if (name == "lqg") {
    // The same Kalman model as the adaptive controllers' filter; the LQR of
    // the exactly sampled cost (zoh_cost: Qd ~ Q h, Rd ~ R h, so R/Q has the
    // meaning of the thesis' per-sample (5.51)).
    const auto cost = adastab::discretize::zoh_cost(A, B, Q, R, s.h);
    adastab::baseline::LqgOptions<double> o;
    o.kalman.delay = adastab::estimate::MeasurementDelay::OneSample;
    o.lqr.N = cost.Nd;
    return std::make_unique<adastab::baseline::Lqg<double>>(b.kalman, cost.Qd, cost.Rd, o);
  }
  if (name == "hinf") {
    // (5.52)-(5.53): w = x_g'', e = [Q^1/2 x; R^1/2 u], measurements [y; x_g'']
    // with the eps = 1e-3 sensor-noise regularisation (docs/baselines_hinf.md).
    const auto g = adastab::baseline::measured_disturbance_plant<double>(A, B, Bz, sm.Cy(), Q, R);
    adastab::baseline::HinfOptions<double> o;
    o.gamma_relative_tolerance = s.hinf_gamma_tolerance;
    const auto design = adastab::baseline::hinf_synthesis(g, o);
    return std::make_unique<adastab::baseline::HinfController<double>>(design, s.h, 1);
  }
  throw UsageError("unknown controller '" + name + "' (known: " + join(controller_names()) + ")");
}

/// One simulation of a controller on a plant.
struct Simulation {
  adastab::simulate::SimulationResult<double> sim;
  pl::Building20Criteria criteria;
  bool has_criteria = false;
  double wall_s = 0;     ///< the loop's wall time
  double design_s = 0;   ///< controller construction
  double peak_force_N = 0;
  std::string status = "ok";
};

/// Runs one controller in the loop on `plant` (the RM or the SM's LinearPlant)
/// under the excitation. Never throws for a run that fails numerically.
inline Simulation simulate_on(adastab::simulate::Plant<double>& plant, Controller& c, const Building& b,
                              const Settings& s, const adastab::io::SampledGroundMotion& xg, const std::string& label,
                              bool progress) {
  pl::Building20SensorOptions so;
  so.h = s.h;
  so.accelerometer_noise_std = s.noise;
  so.ground_noise_std = s.ground_noise;
  so.seed = s.seed;
  auto o = pl::building20_loop_options(b.sm, xg.duration(), so);
  o.divergence_threshold = s.divergence_threshold;
  o.show_progress = progress && s.show_progress;
  o.progress_label = label;
  plant.set_state(Vec::Zero(plant.state_size()));
  adastab::simulate::SampledDataLoop<double> loop(plant, c, o);
  loop.set_disturbance(xg.as_disturbance());
  Simulation r;
  const auto t0 = std::chrono::steady_clock::now();
  r.sim = loop.run();
  r.wall_s = detail::seconds_since(t0);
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

inline void fill_metrics(RunResult& r, double steps) {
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

/// The design + RM run of one controller at rho.
inline Simulation rm_run(const std::string& controller, const Building& b, const Settings& s,
                         const adastab::io::SampledGroundMotion& xg, const std::string& label, double rho) {
  const auto t0 = std::chrono::steady_clock::now();
  auto c = make_controller(controller, b, s, rho);
  const double design = detail::seconds_since(t0);
  auto plant = b.make_rm_plant(s);
  Simulation r = simulate_on(plant, *c, b, s, xg, label, true);
  r.design_s = design;
  return r;
}

/// ||u||_2 of a comparator at rho with the SM's LinearPlant as the plant.
inline double sm_effort(const std::string& controller, const Building& b, const Settings& s,
                        const adastab::io::SampledGroundMotion& xg, double rho) {
  auto c = make_controller(controller, b, s, rho);
  auto plant = b.sm.linear_plant();
  const Simulation r = simulate_on(plant, *c, b, s, xg, "effort match (SM)", false);
  if (!r.has_criteria || r.status != "ok") return std::numeric_limits<double>::infinity();
  return r.criteria.effort;
}

/// Matches a comparator's ||u||_2 to `target` and runs it on the RM (the
/// returned run is the RM run at the rho used). Never throws for a failed
/// match: the best point found is used and the note says why.
/// rho_start > 0 replaces Table 5.6's value as the first point of the search.
inline RunResult matched_run(const std::string& scenario, const std::string& controller, const Building& b,
                             const Settings& s, const adastab::io::SampledGroundMotion& xg, double target,
                             double rho_start = 0) {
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

/// Every selected controller for one scenario. The adaptive controller
/// (ar_lqr_infinite) always runs when a comparator is selected: it is the
/// effort target and the normalisation reference.
inline std::vector<RunResult> run_scenario(const std::string& scenario, const std::vector<std::string>& controllers,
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

inline Run to_run(const RunResult& r) {
  Run out;
  out.scenario = r.scenario;
  out.controller = r.controller;
  out.metrics = r.metrics;
  out.status = r.status;
  return out;
}

// ---------------------------------------------------------------------------
// Report, CSV.
// ---------------------------------------------------------------------------

/// The thesis' normalised value of a table row (0..9 = J1..J8, J_x, Avg) for
/// ar_lqr_infinite / lqg / hinf; nullopt otherwise.
inline std::optional<double> thesis_value(const std::string& scenario, const std::string& controller, int row) {
  int col = controller == "ar_lqr_infinite" ? 0 : controller == "lqg" ? 1 : controller == "hinf" ? 2 : -1;
  if (col < 0) return std::nullopt;
  for (const auto& t : pl::thesis_criteria_tables())
    if (scenario == t.scenario) return t.value[std::size_t(row)][std::size_t(col)];
  return std::nullopt;
}

inline void print_scenario_report(std::ostream& os, const std::vector<RunResult>& runs, const Settings& s) {
  if (runs.empty()) return;
  const std::string& sc = runs.front().scenario;
  const RunResult* ref = nullptr;
  for (const auto& r : runs)
    if (r.controller == "ar_lqr_infinite" && r.run.has_criteria) ref = &r;
  std::string title = sc;
  for (const auto& t : pl::thesis_criteria_tables())
    if (sc == t.scenario) title += std::string(" (thesis Table ") + t.table + ")";
  os << "\n== " << title << ": T = " << fmt(runs.front().run.sim.stop_time, 4) << " s, normalised to ar_lqr_infinite"
     << " (thesis value in brackets)\n";
  std::vector<std::string> header{"crit."};
  for (const auto& r : runs) header.push_back(r.controller);
  Table t(header);
  const auto& rows = pl::thesis_criteria_rows();
  for (int i = 0; i < 10; ++i) {
    std::vector<std::string> row{rows[std::size_t(i)]};
    for (const auto& r : runs) {
      std::string cell = "-";
      if (ref && r.run.has_criteria) {
        try {
          const auto n = pl::normalised(r.run.criteria, ref->run.criteria);
          const double v = i < 9 ? n.ratio(i) : n.average;
          cell = fmt(v, 4);
        } catch (const std::exception&) {
        }
      }
      const auto th = thesis_value(sc, r.controller, i);
      if (th) cell += " (" + fmt(*th, 4) + ")";
      row.push_back(cell);
    }
    t.add(row);
  }
  auto add_abs = [&](const std::string& label, auto get) {
    std::vector<std::string> row{label};
    for (const auto& r : runs) row.push_back(r.run.has_criteria ? fmt(get(r), 4) : "-");
    t.add(row);
  };
  add_abs("J_x [J s]", [](const RunResult& r) { return r.run.criteria.J_x; });
  add_abs("||u||_2 [m s^.5]", [](const RunResult& r) { return r.run.criteria.effort; });
  {
    std::vector<std::string> row{"||u||/||u_ad||"};
    for (const auto& r : runs)
      row.push_back(ref && r.run.has_criteria && ref->run.criteria.effort > 0
                        ? fmt(r.run.criteria.effort / ref->run.criteria.effort, 4)
                        : "-");
    t.add(row);
  }
  {
    std::vector<std::string> row{"R / I"};
    for (const auto& r : runs) {
      if (r.match)
        row.push_back(fmt(r.match->rho, 4) + " (" + fmt(r.match->rho_thesis, 4) + ")");
      else if (uses_estimator(r.controller))
        row.push_back(fmt(s.r, 4));
      else
        row.push_back("-");
    }
    t.add(row);
  }
  add_abs("peak f_a [kN]", [](const RunResult& r) { return r.run.criteria.peak_actuator_force / 1e3; });
  {
    std::vector<std::string> row{"within 897 kN"};
    for (const auto& r : runs) row.push_back(r.run.has_criteria ? (r.run.criteria.within_capacity() ? "yes" : "NO") : "-");
    t.add(row);
  }
  {
    std::vector<std::string> row{"upd mean/max [us]"};
    for (const auto& r : runs)
      row.push_back(fmt(r.run.sim.update_time_mean_us, 3) + " / " + fmt(r.run.sim.update_time_max_us, 3));
    t.add(row);
  }
  {
    std::vector<std::string> row{"plant step [us]"};
    for (const auto& r : runs) row.push_back(fmt(r.metrics.count("plant_step_mean_us") ? r.metrics.at("plant_step_mean_us") : detail::nan(), 3));
    t.add(row);
  }
  {
    std::vector<std::string> row{"wall [s]"};
    for (const auto& r : runs) row.push_back(fmt(r.wall_time_s, 3) + (r.match ? " (" + std::to_string(r.match->sm_evaluations) + " SM + " + std::to_string(r.match->rm_evaluations) + " RM runs)" : ""));
    t.add(row);
  }
  {
    std::vector<std::string> row{"status"};
    for (const auto& r : runs)
      row.push_back(r.status == "ok" ? "ok" : "STOPPED at " + fmt(r.run.sim.stop_time, 4) + " s");
    t.add(row);
  }
  t.print(os);
  for (const auto& r : runs) {
    if (r.match && !r.match->note.empty()) os << "  " << r.controller << " effort match: " << r.match->note << "\n";
    if (r.status != "ok") os << "  " << r.controller << " stopped early: " << r.status << " (partial results)\n";
  }
  // The thesis' claim: the adaptive controller has the lowest J_x at equal effort.
  if (ref) {
    bool lowest = true;
    for (const auto& r : runs)
      if (effort_matched(r.controller) && r.run.has_criteria && r.run.criteria.J_x < ref->run.criteria.J_x) lowest = false;
    os << "  lowest J_x(T) among ar_lqr_infinite, lqg, hinf: " << (lowest ? "ar_lqr_infinite (as the thesis)" : "NOT the adaptive controller") << "\n";
  }
}

/// CSV of one run (stride k): t, x_g'', 10th-floor deflection q10 and absolute
/// acceleration a10, roof deflection and acceleration, J_x(t), the
/// cumulative ||u||_2^2(t), max |f_a| over the storeys [N], and u1..u20.
/// @throws UsageError when the file cannot be written.
inline void write_csv(const std::string& path, const RunResult& r, int stride, double force_unit = 1e6) {
  std::ofstream f(path);
  if (!f) throw UsageError("cannot write '" + path + "'");
  const auto& rec = r.run.sim.record;
  const Eigen::Index nf = rec.output_size();
  f << "t,xg,q10,a10,q_roof,a_roof,J_x,u_norm2,fa_max_N";
  for (Eigen::Index j = 0; j < rec.input_size(); ++j) f << ",u" << (j + 1);
  f << "\n" << std::setprecision(9);
  const auto t = rec.time();
  const auto X = rec.states();
  const auto Y = rec.outputs();
  const auto U = rec.inputs();
  const auto Z = rec.disturbances();
  const auto J = rec.state_cost();
  const Eigen::Index i10 = std::min<Eigen::Index>(9, nf - 1), iroof = nf - 1;
  double u2 = 0;
  for (Eigen::Index k = 0; k < rec.size(); ++k) {
    if (k > 0) u2 += (t(k) - t(k - 1)) * U.row(k - 1).squaredNorm();
    if (k % stride != 0 && k + 1 != rec.size()) continue;
    const double fa = nf > 0 ? force_unit * X.row(k).tail(nf).cwiseAbs().maxCoeff() : 0.0;
    f << t(k) << "," << Z(k, 0) << "," << X(k, i10) << "," << Y(k, i10) << "," << X(k, iroof) << "," << Y(k, iroof)
      << "," << J(k) << "," << u2 << "," << fa;
    for (Eigen::Index j = 0; j < U.cols(); ++j) f << "," << U(k, j);
    f << "\n";
  }
  if (!f) throw UsageError("writing '" + path + "' failed");
}

}  // namespace building
}  // namespace adastab_examples
