// The drill string of thesis Sec. 5.1 (plants/drill_string.hpp): the double
// instantiations, the scenario names, the noise generator and the thesis'
// figures.
#include "adastab/plants/drill_string.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace adastab {
namespace plants {

namespace detail {
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
}  // namespace detail

template struct DrillStringParameters<double>;
template struct FrictionParameters<double>;
template FrictionBranch friction_branch<double>(const FrictionParameters<double>&, double);
template double friction_torque<double>(const FrictionParameters<double>&, double);
template double friction_torque_slope<double>(const FrictionParameters<double>&, double);
template FrictionParameters<double> table_5_3_first_stage<double>();
template FrictionParameters<double> table_5_3_second_stage<double>();
template FrictionParameters<double> table_5_4_T1<double>();
template FrictionParameters<double> table_5_4_T2<double>();
template FrictionParameters<double> single_friction_parameters<double>();
template struct FrictionChannel<double>;
template DsMatrix<double> drill_string_mass_matrix<double>(const DrillStringParameters<double>&);
template DsMatrix<double> drill_string_stiffness_matrix<double>(const DrillStringParameters<double>&);
template DsMatrix<double> drill_string_damping_matrix<double>(const DrillStringParameters<double>&);
template DsMatrix<double> drill_string_A<double>(const DrillStringParameters<double>&);
template DsVector<double> drill_string_B<double>(const DrillStringParameters<double>&);
template DsMatrix<double> drill_string_Bz<double>(const DrillStringParameters<double>&, const std::vector<int>&);
template std::array<double, 3> drill_string_static_twist<double>(const DrillStringParameters<double>&,
                                                                 const std::vector<int>&, const std::vector<double>&);
template struct DrillStringScenario<double>;
template DrillStringScenario<double> drill_string_scenario<double>(const std::string&, std::uint64_t);
template struct SpectralSweep<double>;
template DrillStringScenario<double> spectral_sweep_scenario<double>(const SpectralSweep<double>&, double);
template double steady_state_amplitude<double>(const Eigen::Ref<const DsVector<double>>&,
                                               const Eigen::Ref<const DsVector<double>>&, double, double);
template DrillStringDesign<double> thesis_design<double>(Eigen::Index);
template struct DrillStringMetricWeights<double>;
template class DrillStringPlant<double>;

std::vector<std::string> drill_string_scenario_names() {
  return {"single_friction", "noise_1", "noise_200", "switched_friction", "two_frictions"};
}

const DrillStringThesisFigure* find_drill_string_thesis_figure(std::string_view scenario, std::string_view controller,
                                                               std::string_view metric) {
  for (const auto& f : kDrillStringThesisFigures)
    if (scenario == f.scenario && controller == f.controller && metric == f.metric) return &f;
  return nullptr;
}

}  // namespace plants
}  // namespace adastab
