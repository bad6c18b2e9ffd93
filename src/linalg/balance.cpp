// The double instantiation of balance_state (linalg/balance.hpp).
#include "adastab/linalg/balance.hpp"

namespace adastab {
namespace linalg {

template Eigen::VectorXd balance_state<double>(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                               const Eigen::MatrixXd& C);

}  // namespace linalg
}  // namespace adastab
