// The double instantiations of the steady-state Kalman filter and its factories (kalman.hpp).
#include "adastab/estimate/kalman.hpp"

namespace adastab {
namespace estimate {
template class SteadyStateKalman<double>;
template NoiseCovariances<double> building_covariances<double>(Eigen::Index, Eigen::Index);
namespace detail {
template NoiseCovariances<double> drill_string_covariances<double>(const Eigen::Ref<const Eigen::MatrixXd>&,
                                                                   Eigen::Index);
template KalmanModel<double> full_state_model<double>(const Eigen::Ref<const Eigen::MatrixXd>&,
                                                      const Eigen::Ref<const Eigen::MatrixXd>&,
                                                      const NoiseCovariances<double>&);
}  // namespace detail
}  // namespace estimate
}  // namespace adastab
