// The double instantiations of the zero-order-hold discretisation (zoh.hpp).
#include "adastab/discretize/zoh.hpp"

namespace adastab {
namespace discretize {
namespace detail {
template ZohResult<double> zoh<double>(const Eigen::Ref<const Eigen::MatrixXd>&,
                                       const Eigen::Ref<const Eigen::MatrixXd>&, double);
template ZohResult<double> zoh<double>(const Eigen::Ref<const Eigen::MatrixXd>&,
                                       const Eigen::Ref<const Eigen::MatrixXd>&,
                                       const Eigen::Ref<const Eigen::MatrixXd>&, double);
template ZohCostResult<double> zoh_cost<double>(const Eigen::Ref<const Eigen::MatrixXd>&,
                                                const Eigen::Ref<const Eigen::MatrixXd>&,
                                                const Eigen::Ref<const Eigen::MatrixXd>&,
                                                const Eigen::Ref<const Eigen::MatrixXd>&,
                                                const Eigen::Ref<const Eigen::MatrixXd>&, double);
template ZohCostResult<double> zoh_cost<double>(const Eigen::Ref<const Eigen::MatrixXd>&,
                                                const Eigen::Ref<const Eigen::MatrixXd>&,
                                                const Eigen::Ref<const Eigen::MatrixXd>&,
                                                const Eigen::Ref<const Eigen::MatrixXd>&, double);
}  // namespace detail
}  // namespace discretize
}  // namespace adastab
