// The double instantiation of ArLqrFinite (declared extern template in the
// header).
#include "adastab/control/ar_lqr_finite.hpp"

namespace adastab {
namespace control {

template class ArLqrFinite<double>;

}  // namespace control
}  // namespace adastab
