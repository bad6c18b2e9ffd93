// The double instantiation of RealSchurFactor (linalg/schur.hpp).
#include "adastab/linalg/schur.hpp"

namespace adastab {
namespace linalg {

template class RealSchurFactor<double>;

}  // namespace linalg
}  // namespace adastab
