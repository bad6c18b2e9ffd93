// The double instantiation of baseline/skyhook.hpp (declared extern there).
#include "adastab/baseline/skyhook.hpp"

namespace adastab {
namespace baseline {
template class Skyhook<double>;
}  // namespace baseline
}  // namespace adastab
