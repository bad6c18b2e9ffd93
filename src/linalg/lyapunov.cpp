// The double instantiations of solve_lyapunov (linalg/lyapunov.hpp).
#include "adastab/linalg/lyapunov.hpp"

namespace adastab {
namespace linalg {
namespace detail {

template DenseMatrix<double> solve_lyapunov<double>(const RealSchurFactor<double>&, const MatrixRef<double>&);
template DenseMatrix<double> solve_lyapunov<double>(const MatrixRef<double>&, const MatrixRef<double>&);

}  // namespace detail
}  // namespace linalg
}  // namespace adastab
