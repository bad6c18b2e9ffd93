// The double instantiations of the batch AR fits (ar_fit.hpp).
#include "adastab/identify/ar_fit.hpp"

namespace adastab {
namespace identify {
namespace detail {
template ArFit<double> fit_ar<double>(const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Index,
                                      const ArFitOptions<double>&);
template ArFpeFit<double> fit_ar_fpe<double>(const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Index,
                                             const ArFitOptions<double>&);
}  // namespace detail
}  // namespace identify
}  // namespace adastab
