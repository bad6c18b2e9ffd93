// The double instantiations of baseline/lqr.hpp (declared extern there).
#include "adastab/baseline/lqr.hpp"

namespace adastab {
namespace baseline {
namespace lqr_detail {
template LqrDesign<double> lqr_gain<double>(const Eigen::Ref<const Mat<double>>&, const Eigen::Ref<const Mat<double>>&,
                                            const Eigen::Ref<const Mat<double>>&, const Eigen::Ref<const Mat<double>>&,
                                            const LqrOptions<double>&);
template LqrDesign<double> lqr_gain<double>(const Eigen::Ref<const Mat<double>>&, const Eigen::Ref<const Mat<double>>&,
                                            const Eigen::Ref<const Mat<double>>&, const Eigen::Ref<const Mat<double>>&,
                                            double, const LqrOptions<double>&);
}  // namespace lqr_detail
template class Lqr<double>;
}  // namespace baseline
}  // namespace adastab
