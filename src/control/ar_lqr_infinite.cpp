// The double instantiation of ArLqrInfinite (declared extern template in the
// header).
#include "adastab/control/ar_lqr_infinite.hpp"

namespace adastab {
namespace control {

template class ArLqrInfinite<double>;

}  // namespace control
}  // namespace adastab
