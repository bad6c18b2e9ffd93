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

#include "adastab/identify/shear_building_fit.hpp"
#include "adastab/plants/building20.hpp"
#include "adastab/plants/building20_rm_plant.hpp"

namespace adastab {
namespace plants {

/// X_meas of (A.1): column i = floor deflections [m] under f_static [N] on floor i.
/// @throws InvalidArgument (f_static), NumericalError (K).
Eigen::MatrixXd rm_static_deflections(const ActuatedFrameModel& rm, double f_static);

/// Amp_ik(w) of (A.5) at each frequency [Hz] (unit force on floor k, k < nf;
/// unit base acceleration, k = nf). @throws InvalidArgument, NumericalError.
identify::HarmonicResponseData<double> rm_harmonic_amplitudes(const ActuatedFrameModel& rm,
                                                              const Eigen::VectorXd& f_hz);

struct Building20IdentificationOptions {
  double f_static = 1.0e6;  ///< [N] (linear: any value gives the same k)
  double f_max_hz = 1.02;   ///< thesis: (0, 1.02] Hz
  int n_frequencies = 51;   ///< uniformly spaced, f_q = q f_max / n (0.02 Hz; the thesis gives no count)
  identify::StaticFitOptions static_fit;
  identify::HarmonicFitOptions harmonic_fit;
  /// (A.5) alone is nearly flat along redistributions of mass between
  /// floors on this RM (a plane frame is not a shear building): without a
  /// prior, floors' masses run to 0 or 1e6 kg for a 5 % lower residual, and
  /// M becomes singular. The constructor sets harmonic_fit.mass_prior_weight
  /// = 0.03, which keeps them within 0.8-1.4 x the uniform estimate
  /// (docs/plant_building20.md has the study), and harmonic_fit.tolerance = 1e-10.
  Building20IdentificationOptions();
};

struct Building20Identification {
  Eigen::MatrixXd static_deflections;                ///< X_meas (A.1)
  identify::HarmonicResponseData<double> harmonic;   ///< Amp (A.5)
  identify::StaticFitResult<double> static_fit;      ///< k, report
  identify::HarmonicFitResult<double> harmonic_fit;  ///< m, c, report
  identify::ShearBuildingParameters<double> parameters;  ///< the SM (Table A.1 counterpart)
  double mass_sum() const;
  Building20Model<double> model(const HydraulicActuatorParameters& a = {}) const;
};

/// Appendix A on the RM (see the header comment). @throws as above.
Building20Identification identify_building20_sm(const ActuatedFrameModel& rm,
                                                const Building20IdentificationOptions& o = {});

}  // namespace plants
}  // namespace adastab
