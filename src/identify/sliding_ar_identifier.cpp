// The double instantiations of the sliding AR identifier (sliding_ar_identifier.hpp).
#include "adastab/identify/sliding_ar_identifier.hpp"

namespace adastab {
namespace identify {
template class ArModel<double>;
template class SlidingArIdentifier<double>;
}  // namespace identify
}  // namespace adastab
