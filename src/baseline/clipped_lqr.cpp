// The double instantiation of baseline/clipped_lqr.hpp (declared extern there).
#include "adastab/baseline/clipped_lqr.hpp"

namespace adastab {
namespace baseline {
template class ClippedLqr<double>;
}  // namespace baseline
}  // namespace adastab
