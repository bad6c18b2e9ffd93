// The simplified model identified from the reference model (plants/
// building20_identification.hpp, thesis Appendix A): the static test (one
// CHOLMOD factorisation of K), the harmonic test (one UMFPACK complex LU per
// frequency) and the fits. SuiteSparse is private to this file.
#include "adastab/plants/building20_identification.hpp"

#include <Eigen/Sparse>
#include <Eigen/UmfPackSupport>
#include <cmath>
#include <complex>
#include <string>

#include "adastab/core/error.hpp"
#include "adastab/io/ground_motion.hpp"
#include "adastab/structures/sparse_cholesky.hpp"

namespace adastab {
namespace plants {

Eigen::MatrixXd rm_static_deflections(const ActuatedFrameModel& rm, double f_static) {
  if (!(std::isfinite(f_static) && f_static > 0)) throw InvalidArgument("f_static", "must be finite and > 0");
  const Eigen::Index n = rm.K.rows(), nf = rm.floor_selector.rows();
  if (n < 1 || nf < 1 || rm.floor_selector.cols() != n) throw DimensionError("rm", "inconsistent model sizes");
  structures::SparseCholesky kc;
  kc.factor(rm.K, "the RM stiffness K (static test)");
  const ActuatedFrameModel::SparseMatrix St = rm.floor_selector.transpose();
  Eigen::MatrixXd X(nf, nf);
  Eigen::VectorXd b(n), d(n);
  for (Eigen::Index i = 0; i < nf; ++i) {
    b = f_static * St.col(i);
    kc.solve_into(b, d);
    X.col(i) = rm.floor_selector * d;
  }
  return X;
}

identify::HarmonicResponseData<double> rm_harmonic_amplitudes(const ActuatedFrameModel& rm,
                                                              const Eigen::VectorXd& f_hz) {
  using Cplx = std::complex<double>;
  using CSparse = Eigen::SparseMatrix<Cplx, Eigen::ColMajor, int>;
  if (f_hz.size() < 1 || !f_hz.allFinite() || (f_hz.array() <= 0).any())
    throw InvalidArgument("f_hz", "must list frequencies, finite and > 0");
  const Eigen::Index n = rm.K.rows(), nf = rm.floor_selector.rows();
  if (rm.M.rows() != n || rm.C.rows() != n || rm.ground_load.size() != n || rm.floor_selector.cols() != n)
    throw DimensionError("rm", "inconsistent model sizes");
  Eigen::MatrixXcd Bsrc = Eigen::MatrixXcd::Zero(n, nf + 1);
  {
    const ActuatedFrameModel::SparseMatrix St = rm.floor_selector.transpose();
    for (Eigen::Index k = 0; k < nf; ++k) Bsrc.col(k) = Eigen::VectorXd(St.col(k)).cast<Cplx>();
    Bsrc.col(nf) = rm.ground_load.cast<Cplx>();
  }
  const CSparse Kc = rm.K.cast<Cplx>(), Mc = rm.M.cast<Cplx>(), Cc = rm.C.cast<Cplx>();
  const CSparse Sc = rm.floor_selector.cast<Cplx>();
  identify::HarmonicResponseData<double> out;
  out.frequency_hz = f_hz;
  Eigen::UmfPackLU<CSparse> lu;
  bool analysed = false;
  for (Eigen::Index q = 0; q < f_hz.size(); ++q) {
    const double w = 2.0 * io::kPi * f_hz(q);
    CSparse Z = Kc - Cplx(w * w) * Mc + Cplx(0.0, w) * Cc;
    Z.makeCompressed();
    if (!analysed) {
      lu.analyzePattern(Z);
      analysed = true;
    }
    lu.factorize(Z);
    if (lu.info() != Eigen::Success)
      throw NumericalError("UMFPACK could not factorise the RM dynamic stiffness K - w^2 M + j w C at f = " +
                           std::to_string(f_hz(q)) + " Hz");
    const Eigen::MatrixXcd X = lu.solve(Bsrc);
    out.amplitude.push_back((Sc * X).cwiseAbs());
  }
  return out;
}

Building20IdentificationOptions::Building20IdentificationOptions() {
  // (A.5) alone is nearly flat along redistributions of mass between
  // floors on this RM (a plane frame is not a shear building): without a
  // prior, floors' masses run to 0 or 1e6 kg for a 5 % lower residual, and
  // M becomes singular. rho = 0.03 keeps them within 0.8-1.4 x the uniform
  // estimate (docs/plant_building20.md has the study).
  harmonic_fit.mass_prior_weight = 0.03;
  harmonic_fit.tolerance = 1e-10;
}

double Building20Identification::mass_sum() const { return parameters.mass.sum(); }

Building20Model<double> Building20Identification::model(const HydraulicActuatorParameters& a) const {
  return model_from_shear_building(parameters, a, "SM identified from the RM (Appendix A)");
}

Building20Identification identify_building20_sm(const ActuatedFrameModel& rm,
                                                const Building20IdentificationOptions& o) {
  if (o.n_frequencies < 1) throw InvalidArgument("options.n_frequencies", "must be >= 1");
  Building20Identification r;
  r.static_deflections = rm_static_deflections(rm, o.f_static);
  r.static_fit = identify::fit_storey_stiffnesses(r.static_deflections, o.f_static, o.static_fit);
  r.harmonic = rm_harmonic_amplitudes(rm, identify::uniform_frequencies(o.f_max_hz, o.n_frequencies));
  r.harmonic_fit = identify::fit_masses_and_damping(r.static_fit.stiffness, r.harmonic, o.harmonic_fit);
  r.parameters = r.harmonic_fit.parameters;
  return r;
}

}  // namespace plants
}  // namespace adastab
