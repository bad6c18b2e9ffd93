// FunctionController in double (adastab/simulate/function_controller.hpp): compiled once.
#include "adastab/simulate/function_controller.hpp"

namespace adastab {
namespace simulate {

template class FunctionController<double>;

}  // namespace simulate
}  // namespace adastab
