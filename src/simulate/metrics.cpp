// The cost integrals and the metric weights in double (adastab/simulate/metrics.hpp).
#include "adastab/simulate/metrics.hpp"

namespace adastab {
namespace simulate {

namespace metrics_detail {
template std::string fmt<double>(double);
}  // namespace metrics_detail
template CostSummary<double> cost_at<double>(const SimulationResult<double>&, double);
template CostSummary<double> cost_between<double>(const SimulationResult<double>&, double, double);
template CostSummary<double> total_cost<double>(const SimulationResult<double>&);
template Eigen::MatrixXd motor_energy_weight<double>(double);
template Eigen::MatrixXd beam_state_weight<double>(Eigen::Index, double);

}  // namespace simulate
}  // namespace adastab
