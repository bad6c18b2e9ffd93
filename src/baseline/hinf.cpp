// The double instantiations of baseline/hinf.hpp (declared extern there) and
// its non-template code.
#include "adastab/baseline/hinf.hpp"

namespace adastab {
namespace baseline {

const char* to_string(HinfRejection r) noexcept {
  switch (r) {
    case HinfRejection::None: return "feasible";
    case HinfRejection::XImaginaryAxis: return "X Hamiltonian has imaginary-axis eigenvalues";
    case HinfRejection::XNotComplementary: return "X Hamiltonian's stable subspace is not complementary";
    case HinfRejection::XResidual: return "X Riccati residual above tolerance";
    case HinfRejection::XIndefinite: return "X not positive semidefinite";
    case HinfRejection::YImaginaryAxis: return "Y Hamiltonian has imaginary-axis eigenvalues";
    case HinfRejection::YNotComplementary: return "Y Hamiltonian's stable subspace is not complementary";
    case HinfRejection::YResidual: return "Y Riccati residual above tolerance";
    case HinfRejection::YIndefinite: return "Y not positive semidefinite";
    case HinfRejection::Coupling: return "rho(X Y) >= gamma^2";
    case HinfRejection::ClosedLoopUnstable: return "central controller does not stabilise";
  }
  return "unknown";
}

template GeneralizedPlant<double> measured_disturbance_plant<double>(const Eigen::MatrixXd& A,
                                                                     const Eigen::MatrixXd& B,
                                                                     const Eigen::MatrixXd& Bz,
                                                                     const Eigen::MatrixXd& C,
                                                                     const Eigen::MatrixXd& Q,
                                                                     const Eigen::MatrixXd& R,
                                                                     const Eigen::MatrixXd& Dyu);
template GeneralizedPlant<double> add_measurement_noise<double>(const GeneralizedPlant<double>&,
                                                                const Eigen::Matrix<double, Eigen::Dynamic, 1>&);
template GeneralizedPlant<double> add_measurement_noise<double>(const GeneralizedPlant<double>&, double);
template ClosedLoop<double> closed_loop<double>(const GeneralizedPlant<double>& p, const Eigen::MatrixXd& Ak,
                                                const Eigen::MatrixXd& Bk, const Eigen::MatrixXd& Ck,
                                                const Eigen::MatrixXd& Dk);
template HinfDesign<double> hinf_synthesis<double>(const GeneralizedPlant<double>&, const HinfOptions<double>&);
template class HinfController<double>;

}  // namespace baseline
}  // namespace adastab
