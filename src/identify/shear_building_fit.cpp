// The double instantiations of the shear-building fits (shear_building_fit.hpp) and
// the double-only MINPACK status text.
#include "adastab/identify/shear_building_fit.hpp"

namespace adastab {
namespace identify {

const char* lm_status_text(int s) {
  switch (s) {
    case -3: return "iteration cap reached";
    case -2: return "not started";
    case -1: return "running";
    case 0: return "improper input parameters";
    case 1: return "relative reduction of the sum of squares below ftol";
    case 2: return "relative change of the parameters below xtol";
    case 3: return "relative reduction below ftol and parameter change below xtol";
    case 4: return "residual orthogonal to the Jacobian columns (cosine below gtol)";
    case 5: return "too many function evaluations";
    case 6: return "ftol too small: no further reduction of the sum of squares possible";
    case 7: return "xtol too small: no further improvement of the parameters possible";
    case 8: return "gtol too small: residual orthogonal to the Jacobian to machine precision";
    case 9: return "stopped by the functor";
  }
  return "unknown status";
}

template Eigen::MatrixXd storey_chain_matrix<double>(const Eigen::VectorXd&);
template Eigen::MatrixXcd shear_building_frf<double>(const ShearBuildingParameters<double>&, double);
template Eigen::VectorXd uniform_frequencies<double>(double, Eigen::Index);
template HarmonicResponseData<double> shear_building_amplitudes<double>(const ShearBuildingParameters<double>&,
                                                                        const Eigen::VectorXd&);
template HarmonicFitResult<double> fit_masses_and_damping<double>(const Eigen::VectorXd&,
                                                                  const HarmonicResponseData<double>&,
                                                                  const HarmonicFitOptions&);
namespace shear_detail {
template StaticFitResult<double> fit_storey_stiffnesses<double>(const Eigen::Ref<const Eigen::MatrixXd>&, double,
                                                                const StaticFitOptions&);
}  // namespace shear_detail

}  // namespace identify
}  // namespace adastab
