// The Plant interface in double (adastab/simulate/plant.hpp): compiled once.
#include "adastab/simulate/plant.hpp"

namespace adastab {
namespace simulate {

template class Plant<double>;

}  // namespace simulate
}  // namespace adastab
