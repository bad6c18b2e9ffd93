// The double instantiation of the sampled state estimator (sampled_state_estimator.hpp).
#include "adastab/estimate/sampled_state_estimator.hpp"

namespace adastab {
namespace estimate {
template class SampledStateEstimator<double>;
}  // namespace estimate
}  // namespace adastab
