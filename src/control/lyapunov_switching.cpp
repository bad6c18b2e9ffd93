// The double instantiations of lyapunov_switching.hpp (declared extern
// template in the header).
#include "adastab/control/lyapunov_switching.hpp"

namespace adastab {

template Eigen::VectorXd normalise_control<double>(const Eigen::Ref<const Eigen::VectorXd>&,
                                                   const Eigen::Ref<const Eigen::VectorXd>&,
                                                   const Eigen::Ref<const Eigen::VectorXd>&);
template Eigen::VectorXd denormalise_control<double>(const Eigen::Ref<const Eigen::VectorXd>&,
                                                     const Eigen::Ref<const Eigen::VectorXd>&,
                                                     const Eigen::Ref<const Eigen::VectorXd>&);
template class LyapunovSwitching<double>;

}  // namespace adastab
