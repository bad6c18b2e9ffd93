// The double instantiation of baseline/lqg.hpp (declared extern there).
#include "adastab/baseline/lqg.hpp"

namespace adastab {
namespace baseline {
template class Lqg<double>;
}  // namespace baseline
}  // namespace adastab
