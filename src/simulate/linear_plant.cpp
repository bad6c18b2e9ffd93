// LinearPlant in double (adastab/simulate/linear_plant.hpp): compiled once.
#include "adastab/simulate/linear_plant.hpp"

namespace adastab {
namespace simulate {

template class LinearPlant<double>;

}  // namespace simulate
}  // namespace adastab
