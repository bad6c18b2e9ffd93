// The double instantiations of hinf_norm and hinf_norm_discrete
// (linalg/hinf_norm.hpp).
#include "adastab/linalg/hinf_norm.hpp"

namespace adastab {
namespace linalg {
namespace detail {

template HinfNormResult<double> hinf_norm<double>(const HMatrixRef<double>&, const HMatrixRef<double>&,
                                                  const HMatrixRef<double>&, const HMatrixRef<double>&,
                                                  const HinfNormOptions<double>&);
template HinfNormResult<double> hinf_norm_discrete<double>(const HMatrixRef<double>&, const HMatrixRef<double>&,
                                                           const HMatrixRef<double>&, const HMatrixRef<double>&,
                                                           const HinfNormOptions<double>&);

}  // namespace detail
}  // namespace linalg
}  // namespace adastab
