// The 20-storey building's simplified model (plants/building20.hpp): the
// double instantiations and the double-only code (actuator checks, the thesis
// author's matrices, the excitations).
#include "adastab/plants/building20.hpp"

#include <cmath>
#include <string>

#include "adastab/core/error.hpp"
#include "adastab/io/ground_motion.hpp"

namespace adastab {
namespace plants {

template Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic> drift_operator<double>(Eigen::Index);
template Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic> storey_force_operator<double>(Eigen::Index);
template struct Building20Model<double>;
template Building20Model<double> model_from_shear_building<double>(const identify::ShearBuildingParameters<double>&,
                                                                   const HydraulicActuatorParameters&, std::string);
template Eigen::Matrix<double, Eigen::Dynamic, 1> storey_values<double>(
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>&);
template simulate::LoopOptions<double> building20_loop_options<double>(const Building20Model<double>&, double,
                                                                       const Building20SensorOptions&);

void HydraulicActuatorParameters::validate() const {
  if (!(std::isfinite(a1) && a1 > 0)) throw InvalidArgument("actuator.a1", "must be finite and > 0");
  if (!(std::isfinite(a2) && a2 >= 0)) throw InvalidArgument("actuator.a2", "must be finite and >= 0");
  if (!(std::isfinite(a3) && a3 > 0)) throw InvalidArgument("actuator.a3", "must be finite and > 0");
  if (per_storey < 1) throw InvalidArgument("actuator.per_storey", "must be >= 1");
  if (!(std::isfinite(capacity) && capacity > 0)) throw InvalidArgument("actuator.capacity", "must be finite and > 0");
}

Building20Model<double> load_wasilewski_sm(const std::string& dir, const HydraulicActuatorParameters& actuator) {
  Building20Model<double> m;
  m.M = io::read_numeric_csv(dir + "/mass_matrix_kg.csv", false);
  m.K = io::read_numeric_csv(dir + "/stiffness_matrix_N_per_m.csv", false);
  m.C = io::read_numeric_csv(dir + "/damping_matrix_N_s_per_m.csv", false);
  // The CSVs carry 15 significant digits; symmetrise the last-digit noise.
  m.K = (m.K + m.K.transpose()).eval() / 2.0;
  m.C = (m.C + m.C.transpose()).eval() / 2.0;
  m.actuator = actuator;
  m.source = "thesis author's 20-DOF model (" + dir + ")";
  m.validate();
  return m;
}

io::SampledGroundMotion building20_excitation(const std::string& scenario, const std::string& earthquakes_dir,
                                              const Eigen::VectorXd& rm_frequencies_hz, double h, double duration) {
  if (!(std::isfinite(duration) && duration >= 0.0))
    throw InvalidArgument("duration", "must be finite and >= 0 (0 = the thesis' final time)");
  auto T = [duration](double thesis) { return duration > 0.0 ? duration : thesis; };
  if (scenario == "el_centro") return io::el_centro_1940(earthquakes_dir, h, T(50.0));
  if (scenario == "kobe") return io::kobe_1995(earthquakes_dir, h, T(40.0));
  if (scenario == "sine" || scenario == "polyharmonic") {
    const Eigen::Index nf = scenario == "sine" ? 1 : 10;
    if (rm_frequencies_hz.size() < nf)
      throw InvalidArgument("rm_frequencies_hz", "must hold at least " + std::to_string(nf) +
                                                     " natural frequencies of the RM for '" + scenario + "'");
    const io::SampledGroundMotion ec = io::el_centro_1940(earthquakes_dir, h, 50.0);
    io::SampledGroundMotion s = io::spectrum_matched_polyharmonic(
        ec, rm_frequencies_hz.head(nf), T(scenario == "sine" ? 15.0 : 40.0), h, scenario);
    return s;
  }
  throw InvalidArgument("scenario", "'" + scenario + "' is not one of el_centro, kobe, sine, polyharmonic");
}

}  // namespace plants
}  // namespace adastab
