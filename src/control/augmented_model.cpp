// The double instantiations of augmented_model.hpp (declared extern template
// in the header).
#include "adastab/control/augmented_model.hpp"

namespace adastab {
namespace control {

template struct DiscretePlant<double>;
template void validate_plant<double>(const DiscretePlant<double>&);

namespace detail {
template AugmentedModel<double> augment<double>(const DiscretePlant<double>&, const Eigen::Ref<const Eigen::MatrixXd>&,
                                                const Eigen::Ref<const Eigen::MatrixXd>&,
                                                const Eigen::Ref<const Eigen::MatrixXd>&);
template std::vector<identify::SlidingArOptions<double>> channel_options<double>(
    const std::vector<identify::SlidingArOptions<double>>&, Eigen::Index, bool);
}  // namespace detail

}  // namespace control
}  // namespace adastab
