// examples/common/building20_study_setup.cpp -- the building study's setup
// (building20_study.hpp): names, settings checks, the RM / SM / Kalman model
// of the building, the excitations and Table 5.6's R values.
#include "building20_study.hpp"

#include "adastab/io/ground_motion.hpp"
#include "adastab/plants/building20.hpp"
#include "adastab/plants/building20_criteria.hpp"
#include "adastab/plants/building20_identification.hpp"
#include "adastab/plants/building20_rm_plant.hpp"
#include "adastab/structures/benchmark20_frame.hpp"

namespace adastab_examples {
namespace building {

const std::vector<std::string>& scenario_names() {
  static const std::vector<std::string> v{"el_centro", "kobe", "sine", "polyharmonic"};
  return v;
}

const std::vector<std::string>& controller_names() {
  static const std::vector<std::string> v{"ar_lqr_infinite", "ar_lqr_finite", "lqg", "hinf", "uncontrolled"};
  return v;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::string default_data_dir() {
#ifdef ADASTAB_SOURCE_DIR
  const std::string d = std::string(ADASTAB_SOURCE_DIR) + "/data";
  if (std::filesystem::exists(d + "/benchmark20")) return d;
#endif
  return "data";
}

void Settings::validate() const {
  if (!(std::isfinite(h) && h > 0)) throw UsageError("--h must be finite and > 0 (got " + fmt(h) + ")");
  if (n_max < 1) throw UsageError("--n-max must be >= 1 (got " + std::to_string(n_max) + ")");
  if (S < n_max + 1)
    throw UsageError("--S must be >= n_max + 1 = " + std::to_string(n_max + 1) + " (got " + std::to_string(S) + ")");
  if (S_min < 2 * n_max + 1)
    throw UsageError("--S-min must be >= 2 n_max + 1 = " + std::to_string(2 * n_max + 1) + " (got " +
                     std::to_string(S_min) + ")");
  if (S_min > S) throw UsageError("--S-min (" + std::to_string(S_min) + ") must be <= --S (" + std::to_string(S) + ")");
  if (!(std::isfinite(beta) && beta > 0 && beta < 1)) throw UsageError("--alpha (beta) must be in (0, 1) (got " + fmt(beta) + ")");
  if (plant != "rm" && plant != "sm") throw UsageError("--plant must be rm or sm (got '" + plant + "')");
  if (state != "estimate" && state != "exact")
    throw UsageError("--state must be estimate or exact (got '" + state + "')");
  if (state == "exact" && plant != "sm")
    throw UsageError("--state exact needs --plant sm (the finite-element frame has no state of the simplified model)");
  if (ar_refine != "on" && ar_refine != "off")
    throw UsageError("--ar-refine must be on or off (got '" + ar_refine + "')");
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

adastab::identify::SlidingArOptions<double> Settings::identifier() const {
  adastab::identify::SlidingArOptions<double> o;
  o.capacity = S;
  o.min_samples = S_min;
  o.n_max = n_max;
  if (ar_refine == "off") o.refine_threshold = std::numeric_limits<double>::infinity();
  return o;
}

nlohmann::json Settings::to_json() const {
  nlohmann::json j = {{"h", h},         {"S", S},
          {"S_min", S_min}, {"n_max", n_max},
          {"beta", beta},   {"alpha_policy", alpha_policy}, {"ar_refine", ar_refine}, {"plant", plant}, {"state", state}, {"i_T", horizon}, {"max_growth", max_growth},
          {"R", r},         {"sm", sm},
          {"duration", duration}, {"record", record},
          {"noise", noise}, {"ground_noise", ground_noise},
          {"seed", seed},   {"effort_match", effort_match},
          {"match_tolerance", match_tolerance}, {"substeps", substeps},
          {"hinf_gamma_tolerance", hinf_gamma_tolerance},
          {"sensor_delay_s", h}, {"Q", "blkdiag(K/2, M/2, 0) of the SM (5.49)"},
          {"kalman", "W = 1e-6 I60, V = I20, G = I60 (5.48)"}};
  j["faults"] = fault_specs;
  return j;
}

namespace detail {
double nan() { return std::numeric_limits<double>::quiet_NaN(); }
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace detail

bool uses_estimator(const std::string& c) { return c == "ar_lqr_infinite" || c == "ar_lqr_finite"; }
bool effort_matched(const std::string& c) { return c == "lqg" || c == "hinf"; }

Building::Building(const Settings& s)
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

adastab::structures::RayleighCoefficients<double> Building::damping() {
  return adastab::structures::RayleighCoefficients<double>::thesis();
}

pl::ActuatedFramePlant Building::make_rm_plant(const Settings& s) const {
  pl::ActuatedFramePlantOptions o;
  o.substeps = s.substeps;
  o.force_unit = sm.force_unit;
  return pl::ActuatedFramePlant(rm_model, sm.actuator, o);
}

adastab::io::SampledGroundMotion excitation(const std::string& scenario, const Building& b, const Settings& s) {
  if (scenario == "record") {
    if (s.record.empty()) throw UsageError("scenario 'record' needs --record FILE");
    return adastab::io::load_ground_motion(s.record, s.h, s.duration);
  }
  if (std::find(scenario_names().begin(), scenario_names().end(), scenario) == scenario_names().end())
    throw UsageError("unknown scenario '" + scenario + "' (known: " + join(scenario_names()) + ", record)");
  return pl::building20_excitation(scenario, s.data_dir + "/earthquakes", b.rm_frequencies, s.h, s.duration);
}

double thesis_rho(const std::string& scenario, const std::string& controller) {
  for (const auto& t : pl::thesis_criteria_tables())
    if (scenario == t.scenario) return controller == "hinf" ? t.R_hinf : t.R_lqg;
  return controller == "hinf" ? 2e8 : 5e6;
}

}  // namespace building
}  // namespace adastab_examples
