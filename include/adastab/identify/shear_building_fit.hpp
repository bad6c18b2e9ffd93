// adastab/identify/shear_building_fit.hpp -- identification of a shear-
// building model (the simplified model, SM, of thesis Sec. 5.2) from static
// and harmonic responses, as thesis Appendix A does (Eqs. (A.1)-(A.5)).
// Generic: the responses may come from any structure (the finite-element
// reference model through plants/building20.hpp, a test rig, a synthetic
// shear building in the tests).
//
// Model (thesis (5.33)-(5.35), standard indexing)
// -----------------------------------------------
//  n floors, storey j joins floor j-1 and floor j (floor 0 = the restrained
//  ground), M = diag(m_1..m_n), and
//      K_jj = k_j + k_{j+1} (k_{n+1} = 0),  K_{j,j+1} = K_{j+1,j} = -k_{j+1},
//  C likewise with c_j. (5.34) prints -k_19 in the last off-diagonal entry; the
//  tridiagonal pattern above is what it means and what the thesis author's
//  matrices (data/benchmark20/wasilewski_20dof_model/) are.
//  Equation of motion M q'' + C q' + K q = F + M 1 x_e'' (5.33); the base
//  input enters through M 1 (its sign only flips the response, not the
//  amplitudes fitted below).
//
// Static stiffness fit (A.1)-(A.2)
// --------------------------------
//  X_meas (n x n): column i = floor deflections under f_static on floor i.
//      xi = argmin || X_meas - K(xi)^-1 f_static ||_F^2.
//  For a shear building the flexibility is linear in the storey compliances
//  phi_j = 1/k_j: (K^-1)_il = sum_{j <= min(i,l)} phi_j. So (A.2) written in
//  phi is a LINEAR least-squares problem; its solution (column-pivoting QR)
//  is the exact minimiser whenever every phi_j > 0 and is the starting point
//  of the Levenberg-Marquardt solve in theta = log k (which keeps k > 0 and
//  handles data whose unconstrained optimum has a phi_j <= 0: those start at
//  a small positive value). The LM runs with the analytic Jacobian
//  d(K^-1)/dk_j = -(K^-1 s_j)(K^-1 s_j)', s_j = e_j - e_{j-1}.
//
// Harmonic mass and damping fit (A.3)-(A.5)
// -----------------------------------------
//  Data: at frequencies w (rad/s), Amp_ik(w) = steady-state amplitude of
//  floor i under a unit-amplitude harmonic source k: a force on floor k
//  (k = 1..n) or the base acceleration (k = n+1). Model (A.4) restricted to
//  the displacements: G(jw) = Z(w)^-1 [I, M 1], Z = K - w^2 M + j w C
//  (complex symmetric, K from the static fit, fixed), and
//      (kappa, lambda) = argmin sum_{i,k,w} [ s_k (|g_ik(jw)| - Amp_ik(w)) ]^2.  (A.5)
//  s_k is a per-source scale: the thesis' "sinusoidal force with constant
//  amplitude" does not state the amplitudes, and with unit forces (metres per
//  newton, ~1e-8) and a unit base acceleration (~0.1 m) the unweighted sum
//  would ignore the 20 force sources. Default (HarmonicWeighting::PerSourcePeak):
//  s_k = 1 / max_{i,w} Amp_ik, i.e. (A.5) with the amplitudes of each source
//  chosen so that its largest measured response is 1 m; Unweighted: s_k = 1.
//  By reciprocity the force block Z^-1 is complex symmetric, so the pair
//  (i, k), (k, i) enters as one residual of weight sqrt(s_k^2 + s_i^2) on the
//  weighted mean of the two data values: the same objective up to a
//  constant, with 230 instead of 420 residuals per frequency for n = 20.
//  Levenberg-Marquardt in theta = (theta_m, log c), m = m0 exp(theta_m), with
//  the analytic Jacobian
//      dG/dm_j = H e_j (w^2 e_j' G + e_{n+1}'),  dG/dc_j = -j w (H s_j)(s_j' G),
//      d|g|/dp = Re(conj(g) dg/dp) / |g|,       H = Z^-1.
//  Starting point m0 (when not given), from the lowest-frequency base
//  response, which is quasi-static, G_base(w -> 0) = K^-1 M 1:
//  InitialMass::Uniform (default) spreads the total 1' K Amp_base(w_min)
//  evenly; InitialMass::QuasiStatic takes m ~ K Amp_base(w_min) floor by floor
//  (exact for shear-building data; on a real structure the differences of
//  large K entries amplify the static model error). Dampers stiffness-
//  proportional, c_j = (2 zeta_0 / w_1) k_j, w_1 the first natural frequency
//  of (K, M_0), zeta_0 = initial_damping_ratio.
//  Regularisation (off by default: (A.5) literally). On data that no shear
//  building fits exactly, (A.5) can be nearly flat along redistributions of
//  mass between floors, and masses then drift to 0 (M singular). Two
//  options: mass_prior_weight = rho > 0 appends the residuals
//  mu theta_m,j, mu = rho ||s_k Amp||_F / sqrt(n) (a weak Gaussian prior on
//  log(m_j / m0_j): it fixes the flat directions and costs little where the
//  data decide); mass_bound_ratio = r > 1 maps theta_m smoothly into
//  m_j in [m0_j / r, m0_j r] (m = m0 exp(L tanh(theta / L)), L = log r),
//  which converges slowly when bounds are active.
//
// Solver (Eigen's unsupported NonLinearOptimization, the MINPACK lmder port)
// -------------------------------------------------------------------------
//  minimizeInit + minimizeOneStep, at most max_iterations steps (an iteration
//  = one Jacobian, QR and trust-region update); every run reports the MINPACK
//  status, the iterations, the function evaluations and the initial and
//  final cost. converged = MINPACK stopped on its tolerances (statuses 1-4)
//  or on "tolerance too small, no further reduction possible" (6-8, the
//  exact-data case); the cap, the evaluation limit (5) and improper input
//  are reported as not converged -- never silent, never thrown: the caller
//  decides (plants/building20.hpp reports it).
//
// Preconditions (checked; the exception names the argument)
// ---------------------------------------------------------
//  n >= 1; X_meas n x n finite; f_static finite > 0; stiffness (n) finite > 0;
//  data: at least one frequency, finite > 0, one amplitude matrix n x (n+1)
//  per frequency, finite >= 0, no source with all-zero amplitudes under
//  PerSourcePeak; initial masses / dampers empty or n, finite > 0;
//  max_iterations >= 1; tolerance > 0; initial_damping_ratio > 0;
//  mass_prior_weight finite >= 0; mass_bound_ratio 0 or finite > 1; a
//  positive quasi-static mass estimate when initial_mass is empty.
// @throws adastab::DimensionError, adastab::InvalidArgument as above.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <string>
#include <vector>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"

namespace adastab {
namespace identify {

/// m_j, k_j, c_j of the shear building (storey j below floor j).
template <typename Scalar = double>
struct ShearBuildingParameters {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  Vector mass;       ///< kappa [kg]
  Vector stiffness;  ///< xi [N/m]
  Vector damping;    ///< lambda [N s/m]
  Eigen::Index floors() const noexcept { return stiffness.size(); }
};

/// The tridiagonal storey-chain matrix of (5.34) from the storey values p_j.
/// @throws InvalidArgument (empty, non-finite).
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> storey_chain_matrix(
    const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& p);

/// Sum of squares objective, solver state and outcome of one LM run.
struct LevenbergMarquardtReport {
  int status = -2;             ///< Eigen::LevenbergMarquardtSpace::Status (or -3: iteration cap)
  std::string status_text;     ///< what the status means
  bool converged = false;      ///< see the header comment
  int iterations = 0;          ///< Jacobian evaluations / trust-region steps
  int function_evaluations = 0;
  double initial_cost = 0.0;   ///< ||r(theta_0)||_2
  double final_cost = 0.0;     ///< ||r(theta*)||_2
};

/// What a LevenbergMarquardtReport::status means (src/identify/shear_building_fit.cpp).
const char* lm_status_text(int s);

namespace shear_detail {

template <typename Scalar>
using Vec = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
template <typename Scalar>
using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

}  // namespace shear_detail

/// Complex displacement response G(jw) = (K - w^2 M + j w C)^-1 [I, M 1]
/// (n x (n+1); column n = unit base acceleration), Eq. (A.4).
/// @throws DimensionError, InvalidArgument (sizes, non-finite, w < 0).
template <typename Scalar>
Eigen::Matrix<std::complex<Scalar>, Eigen::Dynamic, Eigen::Dynamic> shear_building_frf(
    const ShearBuildingParameters<Scalar>& p, Scalar omega);

/// Harmonic measurements: amplitude[q](i, k) = Amp_ik at frequency_hz(q).
template <typename Scalar = double>
struct HarmonicResponseData {
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> frequency_hz;
  std::vector<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>> amplitude;
};

/// n_freq uniformly spaced frequencies in (0, f_max]: f_q = q f_max / n_freq, q = 1..n_freq.
/// @throws InvalidArgument.
template <typename Scalar = double>
Eigen::Matrix<Scalar, Eigen::Dynamic, 1> uniform_frequencies(Scalar f_max_hz, Eigen::Index n_freq);

/// |G(j 2 pi f)| of a known shear building at every frequency (synthetic data).
template <typename Scalar>
HarmonicResponseData<Scalar> shear_building_amplitudes(const ShearBuildingParameters<Scalar>& p,
                                                       const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& f_hz);

// ---- static fit (A.1)-(A.2) ------------------------------------------------------

struct StaticFitOptions {
  int max_iterations = 200;
  double tolerance = 1e-12;  ///< MINPACK ftol = xtol
};

template <typename Scalar = double>
struct StaticFitResult {
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> stiffness;        ///< xi [N/m]
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> linear_compliance;  ///< unconstrained LS phi (may be <= 0)
  Scalar relative_residual = Scalar(0);  ///< ||X_meas - f K^-1||_F / ||X_meas||_F
  LevenbergMarquardtReport report;
};

namespace shear_detail {
/// The implementation behind fit_storey_stiffnesses on the Scalar type
/// (identify/shear_building_fit_impl.hpp; the double instantiation is compiled
/// once, in src/identify/shear_building_fit.cpp). Same preconditions and result.
template <typename Scalar>
StaticFitResult<Scalar> fit_storey_stiffnesses(const Eigen::Ref<const Mat<Scalar>>& X_meas, Scalar f_static,
                                               const StaticFitOptions& options);
}  // namespace shear_detail

/// (A.2): storey stiffnesses from the static deflections (header).
/// @throws DimensionError, InvalidArgument.
template <typename Derived>
StaticFitResult<typename Derived::Scalar> fit_storey_stiffnesses(const Eigen::MatrixBase<Derived>& X_meas,
                                                                 typename Derived::Scalar f_static,
                                                                 const StaticFitOptions& options = {}) {
  return shear_detail::fit_storey_stiffnesses<typename Derived::Scalar>(X_meas, f_static, options);
}

// ---- harmonic fit (A.3)-(A.5) ----------------------------------------------------

enum class HarmonicWeighting {
  PerSourcePeak,  ///< s_k = 1 / max_{i,w} Amp_ik (default; see the header)
  Unweighted      ///< s_k = 1: (A.5) literally, unit forces and unit base acceleration
};

/// Starting masses when HarmonicFitOptions::initial_mass is empty.
enum class InitialMass {
  Uniform,     ///< m_j = (1' K Amp_base(w_min)) / n: the quasi-static total mass, spread evenly
  QuasiStatic  ///< m = K Amp_base(w_min) floor by floor (exact for a shear building's data)
};

struct HarmonicFitOptions {
  int max_iterations = 200;
  double tolerance = 1e-12;
  HarmonicWeighting weighting = HarmonicWeighting::PerSourcePeak;
  InitialMass initial_mass_rule = InitialMass::Uniform;
  /// Masses kept within [m0_j / r, m0_j r] (smooth map, header); 0 = unbounded.
  double mass_bound_ratio = 0.0;
  /// rho of the weak prior on log(m_j / m0_j) (header); 0 = none (A.5 literally).
  double mass_prior_weight = 0.0;
  Eigen::VectorXd initial_mass;     ///< empty: initial_mass_rule
  Eigen::VectorXd initial_damping;  ///< empty: stiffness-proportional at initial_damping_ratio
  double initial_damping_ratio = 0.05;
};

template <typename Scalar = double>
struct HarmonicFitResult {
  ShearBuildingParameters<Scalar> parameters;       ///< identified m, the given k, identified c
  ShearBuildingParameters<Scalar> initial;          ///< the starting point
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> source_weight;  ///< s_k
  Scalar relative_residual = Scalar(0);  ///< ||r*|| / ||s_k Amp||
  LevenbergMarquardtReport report;
};

/// (A.5): masses and dampers from harmonic amplitudes, stiffness given (header).
/// @throws DimensionError, InvalidArgument.
template <typename Scalar>
HarmonicFitResult<Scalar> fit_masses_and_damping(const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& stiffness,
                                                 const HarmonicResponseData<Scalar>& data,
                                                 const HarmonicFitOptions& options = {});

}  // namespace identify
}  // namespace adastab

#include "adastab/identify/shear_building_fit_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace identify {
extern template Eigen::MatrixXd storey_chain_matrix<double>(const Eigen::VectorXd&);
extern template Eigen::MatrixXcd shear_building_frf<double>(const ShearBuildingParameters<double>&, double);
extern template Eigen::VectorXd uniform_frequencies<double>(double, Eigen::Index);
extern template HarmonicResponseData<double> shear_building_amplitudes<double>(const ShearBuildingParameters<double>&,
                                                                               const Eigen::VectorXd&);
extern template HarmonicFitResult<double> fit_masses_and_damping<double>(const Eigen::VectorXd&,
                                                                         const HarmonicResponseData<double>&,
                                                                         const HarmonicFitOptions&);
namespace shear_detail {
extern template StaticFitResult<double> fit_storey_stiffnesses<double>(const Eigen::Ref<const Eigen::MatrixXd>&,
                                                                       double, const StaticFitOptions&);
}  // namespace shear_detail
}  // namespace identify
}  // namespace adastab
