// The double instantiations of the companion-form realisation (companion.hpp).
#include "adastab/identify/companion.hpp"

namespace adastab {
namespace identify {
template class CompanionSpectralRadius<double>;
template Eigen::Matrix<double, 1, Eigen::Dynamic> companion_output<double>(Eigen::Index);
namespace detail {
template Eigen::MatrixXd companion_matrix<double>(const Eigen::Ref<const Eigen::VectorXd>&);
template Eigen::VectorXd companion_state<double>(const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Index);
template double ar_spectral_radius<double>(const Eigen::Ref<const Eigen::VectorXd>&);
template Eigen::MatrixXd continuous_generator<double>(const Eigen::Ref<const Eigen::MatrixXd>&, double);
}  // namespace detail
}  // namespace identify
}  // namespace adastab
