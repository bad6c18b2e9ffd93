// The double instantiations of the effort-matched tuning (effort_matching.hpp).
#include "adastab/tune/effort_matching.hpp"

namespace adastab {
namespace tune {
template class ControlEffortL2<double>;
namespace effort_detail {
template EffortMatchingResult<double> match_effort<double>(const std::function<double(double)>&, double,
                                                           const EffortMatchingOptions<double>&);
}  // namespace effort_detail
}  // namespace tune
}  // namespace adastab
