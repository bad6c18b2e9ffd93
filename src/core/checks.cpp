// The double instantiations of the eigenvalue-based argument checks of
// core/checks.hpp (declared extern template there).
#include "adastab/core/checks.hpp"

namespace adastab {
namespace detail {

template void check_positive_semidefinite<double>(const char*, const Eigen::Ref<const Eigen::MatrixXd>&, double);
template void check_positive_definite<double>(const char*, const Eigen::Ref<const Eigen::MatrixXd>&, double);

}  // namespace detail
}  // namespace adastab
