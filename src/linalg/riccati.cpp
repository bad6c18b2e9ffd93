// The double instantiations of solve_dare, solve_care and solve_dre
// (linalg/riccati.hpp).
#include "adastab/linalg/riccati.hpp"

namespace adastab {
namespace linalg {
namespace riccati_detail {

template RiccatiResult<double> solve_dare<double>(const MatrixRef<double>&, const MatrixRef<double>&,
                                                  const MatrixRef<double>&, const MatrixRef<double>&,
                                                  const RiccatiOptions<double>&);
template RiccatiResult<double> solve_care<double>(const MatrixRef<double>&, const MatrixRef<double>&,
                                                  const MatrixRef<double>&, const MatrixRef<double>&,
                                                  const RiccatiOptions<double>&);
template DreResult<double> solve_dre<double>(const MatrixRef<double>&, const MatrixRef<double>&,
                                             const MatrixRef<double>&, const MatrixRef<double>&, int,
                                             const MatrixRef<double>&, const DreOptions<double>&);

}  // namespace riccati_detail
}  // namespace linalg
}  // namespace adastab
