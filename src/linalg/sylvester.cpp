// The double instantiations of the Sylvester / Stein-Sylvester solvers
// (linalg/sylvester.hpp) and their double-only message helpers.
#include "adastab/linalg/sylvester.hpp"

namespace adastab {
namespace linalg {
namespace detail {

void throw_singular(const EquationInfo& info, const std::string& why) {
  throw NotWellPosedError(info.argument,
                          std::string("invalid: ") + info.equation + " has no unique solution (" + why + ")");
}

const EquationInfo& sylvester_info() {
  static const EquationInfo info{"A and B", "A X + X B = C", "A", "B"};
  return info;
}

const EquationInfo& stein_sylvester_info() {
  static const EquationInfo info{"A and B", "X - A X B = C", "A", "B"};
  return info;
}

template DenseMatrix<double> solve_sylvester<double>(const RealSchurD&, const RealSchurD&, const MatrixRef<double>&);
template DenseMatrix<double> solve_sylvester<double>(const RealSchurD&, const MatrixRef<double>&,
                                                     const MatrixRef<double>&);
template DenseMatrix<double> solve_sylvester<double>(const MatrixRef<double>&, const RealSchurD&,
                                                     const MatrixRef<double>&);
template DenseMatrix<double> solve_sylvester<double>(const MatrixRef<double>&, const MatrixRef<double>&,
                                                     const MatrixRef<double>&);
template DenseMatrix<double> solve_stein_sylvester<double>(const RealSchurD&, const RealSchurD&,
                                                           const MatrixRef<double>&);
template DenseMatrix<double> solve_stein_sylvester<double>(const RealSchurD&, const MatrixRef<double>&,
                                                           const MatrixRef<double>&);
template DenseMatrix<double> solve_stein_sylvester<double>(const MatrixRef<double>&, const RealSchurD&,
                                                           const MatrixRef<double>&);
template DenseMatrix<double> solve_stein_sylvester<double>(const MatrixRef<double>&, const MatrixRef<double>&,
                                                           const MatrixRef<double>&);

}  // namespace detail
}  // namespace linalg
}  // namespace adastab
