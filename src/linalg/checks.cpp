// The double instantiations of the PBH test, the spectral radius and the
// Gelfand bound (linalg/checks.hpp).
#include "adastab/linalg/checks.hpp"

namespace adastab {
namespace linalg {
namespace detail {

template bool pbh_full_rank<double>(const RealMatrixRef<double>&, const RealMatrixRef<double>&, bool, TimeDomain,
                                    double);
template double spectral_radius<double>(const RealMatrixRef<double>&);
template double gelfand_bound<double>(const RealMatrixRef<double>&, int, GelfandNorm);

}  // namespace detail
}  // namespace linalg
}  // namespace adastab
