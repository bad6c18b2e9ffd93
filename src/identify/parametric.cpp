// The double instantiations of the parametric disturbance models (parametric.hpp).
#include "adastab/identify/parametric.hpp"

namespace adastab {
namespace identify {
template class ParametricDisturbanceModel<double>;
template class MovingLoadModel<double>;
template class SinusoidModel<double>;
}  // namespace identify
}  // namespace adastab
