// adastab/plants/building20_identification.hpp -- the simplified model (SM)
// of the 20-storey building identified from the finite-element reference
// model (RM) as thesis Appendix A does: the RM is treated as the real
// structure, known only through its static and harmonic responses at the 20
// floors (the floor selector S: mean ux of a floor's joints).
//
// Experiments on the RM
// ---------------------
//  Static (A.1): a force f_static on floor i, shared equally by the floor's
//  joints (the load S' e_i f_static: S has 1/6 on each joint), for i = 1..20;
//  X_meas(:, i) = S K^-1 S' e_i f_static: one CHOLMOD factorisation of K and
//  20 solves.
//  Harmonic (A.3): a unit sinusoidal force on floor k (same load pattern), k =
//  1..20, and a unit sinusoidal base acceleration (load p_g); the steady-state
//  floor amplitudes at each frequency are
//      Amp(:, k) = | S (K - w^2 M + j w C)^-1 b_k |,
//  computed directly from the complex frequency response (one UMFPACK complex
//  LU per frequency, the symbolic analysis shared), which is what a time
//  simulation to steady state would measure, without its transient and
//  windowing errors. The thesis' band (0, 1.02] Hz "chosen to cover the first
//  three modes" of ITS RM (1.016 Hz third mode); this RM's third mode is
//  1.30 Hz (docs/reference_model.md), so (0, 1.02] covers two. The default
//  keeps the thesis' 1.02 Hz; f_max_hz is an option (docs/plant_building20.md
//  compares 1.02 and 1.35 Hz).
// Fits: identify::fit_storey_stiffnesses (A.2), then
// identify::fit_masses_and_damping (A.5) with K fixed (identify/
// shear_building_fit.hpp has the algorithms, weights and starting points).
//
// @throws adastab::InvalidArgument / DimensionError bad options or model;
//         adastab::NumericalError a factorisation fails (K not positive
//         definite, a singular dynamic stiffness). Non-convergence of a fit is
//         reported in its LevenbergMarquardtReport, not thrown.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/UmfPackSupport>
#include <complex>
#include <string>

#include "adastab/core/error.hpp"
#include "adastab/identify/shear_building_fit.hpp"
#include "adastab/plants/building20.hpp"
#include "adastab/plants/building20_rm_plant.hpp"
#include "adastab/structures/sparse_cholesky.hpp"

namespace adastab {
namespace plants {

/// X_meas of (A.1): column i = floor deflections [m] under f_static [N] on floor i.
/// @throws InvalidArgument (f_static), NumericalError (K).
inline Eigen::MatrixXd rm_static_deflections(const ActuatedFrameModel& rm, double f_static) {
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

/// Amp_ik(w) of (A.5) at each frequency [Hz] (unit force on floor k, k < nf;
/// unit base acceleration, k = nf). @throws InvalidArgument, NumericalError.
inline identify::HarmonicResponseData<double> rm_harmonic_amplitudes(const ActuatedFrameModel& rm,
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

struct Building20IdentificationOptions {
  double f_static = 1.0e6;  ///< [N] (linear: any value gives the same k)
  double f_max_hz = 1.02;   ///< thesis: (0, 1.02] Hz
  int n_frequencies = 51;   ///< uniformly spaced, f_q = q f_max / n (0.02 Hz; the thesis gives no count)
  identify::StaticFitOptions static_fit;
  identify::HarmonicFitOptions harmonic_fit;
  Building20IdentificationOptions() {
    // (A.5) alone is nearly flat along redistributions of mass between
    // floors on this RM (a plane frame is not a shear building): without a
    // prior, floors' masses run to 0 or 1e6 kg for a 5 % lower residual, and
    // M becomes singular. rho = 0.03 keeps them within 0.8-1.4 x the uniform
    // estimate (docs/plant_building20.md has the study).
    harmonic_fit.mass_prior_weight = 0.03;
    harmonic_fit.tolerance = 1e-10;
  }
};

struct Building20Identification {
  Eigen::MatrixXd static_deflections;                ///< X_meas (A.1)
  identify::HarmonicResponseData<double> harmonic;   ///< Amp (A.5)
  identify::StaticFitResult<double> static_fit;      ///< k, report
  identify::HarmonicFitResult<double> harmonic_fit;  ///< m, c, report
  identify::ShearBuildingParameters<double> parameters;  ///< the SM (Table A.1 counterpart)
  double mass_sum() const { return parameters.mass.sum(); }
  Building20Model<double> model(const HydraulicActuatorParameters& a = {}) const {
    return model_from_shear_building(parameters, a, "SM identified from the RM (Appendix A)");
  }
};

/// Appendix A on the RM (see the header comment). @throws as above.
inline Building20Identification identify_building20_sm(const ActuatedFrameModel& rm,
                                                       const Building20IdentificationOptions& o = {}) {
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
