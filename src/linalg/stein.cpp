// The double instantiations of solve_stein (linalg/stein.hpp).
#include "adastab/linalg/stein.hpp"

namespace adastab {
namespace linalg {
namespace detail {

template DenseMatrix<double> solve_stein<double>(const RealSchurFactor<double>&, const MatrixRef<double>&);
template DenseMatrix<double> solve_stein<double>(const MatrixRef<double>&, const MatrixRef<double>&);

}  // namespace detail
}  // namespace linalg
}  // namespace adastab
