// adastab/plants/building20.hpp -- the 20-storey building of thesis Sec. 5.2:
// the simplified model (SM) with its hydraulic actuators and accelerometers
// as a state-space plant, the LQ weights and the Kalman-filter design data.
// Companion headers:
//   plants/building20_rm_plant.hpp        the finite-element reference model (RM) as
//                                         a simulation-engine plant (Newmark inside advance)
//   plants/building20_identification.hpp  the SM identified from the RM (Appendix A)
//   plants/building20_criteria.hpp        J1-J8 (Table 5.7), J_x (5.58), Tables 5.8-5.11
// docs/plant_building20.md describes the choices and the measured numbers.
//
// Structure (Eq. (5.33)-(5.35))
// -----------------------------
//  q in R^20: floor displacements RELATIVE TO THE GROUND, floors L2 .. Roof
//  (the basement and the restrained first floor are not modelled). With x_g''
//  the horizontal ground acceleration,
//      M q'' + C q' + K q = 6 Z2 f_a - M 1 x_g''.
//  The thesis writes + M 1 x_e'' (5.33); its accelerometer map (5.44) gives the
//  ABSOLUTE acceleration q'' - x_e'', so its x_e = -x_g: same physics, the
//  record's sign flipped. Here the disturbance input is x_g'' itself (what the
//  ground accelerometer measures), Bz = [0; -1; 0], and y = C x is the
//  absolute floor acceleration q'' + x_g'' exactly (no feedthrough), the same
//  convention as the finite-element RM (structures/frame2d.hpp: p_g = -M r).
//
// Actuators (Eqs. (5.36)-(5.42), parameters (5.37))
// -------------------------------------------------
//  Six hydraulic actuators per storey act as one (the same command u_k):
//      f_ak' = a1 (u_k - d_k) - a2 d_k' - a3 f_ak,   d = Z1 q   (5.36), (5.38), (5.40)
//  a1 = 5.813e9 N/(m s), a2 = 5.464e7 N/m, a3 = 1.621e3 1/s; u_k is the
//  commanded stroke [m] (a servo-valve loop: the force follows a1 (u - d)),
//  f_ak the force of ONE actuator [N]; the storey force on the floors is
//  6 Z2 f_a (5.41), Z2 = Z1'. At rest (f_a' = 0, d' = 0) the actuator is a
//  spring towards the command: f_a = (a1 / a3)(u - d), static gain
//  a1/a3 = 3.586e6 N/m per actuator (HydraulicActuatorParameters::static_gain).
//  The thesis says these parameters "correspond to the hydraulic actuator of
//  capacity equal to 897 kN": capacity is the force per actuator against
//  which the peak |f_a| of every run is reported (building20_criteria.hpp).
//  Its time constant 1/a3 = 0.62 ms is far below h = 10 ms.
//
// State space (Eqs. (5.43)-(5.44)), x = [q; q'; f_a / s] (60), u (20), z = x_g'' (1):
//      A = [[0, I, 0], [-M^-1 K, -M^-1 C, 6 s M^-1 Z2], [-(a1/s) Z1, -(a2/s) Z1, -a3 I]],
//      B = [0; 0; (a1/s) I],  Bz = [0; -1; 0],  C = [-M^-1 K, -M^-1 C, 6 s M^-1 Z2],
//  s = force_unit: the actuator-force states are in MN by default (s = 1e6 N).
//  Why not the thesis' N: with f_a in N the model is badly scaled (entries of
//  A from 1 to a1 = 5.8e9; ||Ad||_F = 2.0e7 at h = 0.01 s). zoh and the PBH
//  tests balance the state (linalg/balance.hpp), so the Kalman filter now
//  builds in N too, but a well-scaled state is the better-conditioned one for
//  every other solver.
//  force_unit = 1 gives the thesis' layout exactly; the dynamics are the
//  same in any unit (a diagonal similarity).
//  Building20Model::linear_plant() is the simulate::LinearPlant (exact ZOH of
//  u, first-order hold of x_g'' between samples); the RM plant uses the same
//  state layout, input, disturbance and output, so a controller or filter
//  designed on the SM runs unchanged on the RM.
//
// Weights and filter (Eqs. (5.45)-(5.50))
// ---------------------------------------
//  Q = blkdiag(K/2, M/2, 0) (5.49) with the SM's K and M: x'Qx is the
//  structure's elastic + kinetic energy (in relative coordinates); R = 5e6 I20
//  (5.50). Kalman design (5.45)-(5.48): ZOH discretisation at h of (A, B, Bz),
//  measurement y = C x (20 accelerometers), G = I60, W = 1e-6 I60, V = I20
//  (estimate::building_covariances); the ground accelerometer provides the
//  known input x_g''. Sensors (Sec. 5.2): idealised, one-sample delay
//  tau = h = 0.01 s (simulate loop option sensor_delay and the filter's
//  MeasurementDelay::OneSample), optional Gaussian noise (not given in the
//  thesis, docs/interpretations.md#building-reference-model: off by default). building20_loop_options()
//  collects these.
//
// The thesis author's own SM (data/benchmark20/wasilewski_20dof_model/,
// README there): load_wasilewski_sm() reads its M, K, C (kg, N/m, N s/m,
// floor 1 = the first floor above ground); they are the Table A.1 values
// (checked in the test) and serve as an alternative SM for comparison.
//
// Preconditions (checked; the exception names the argument)
// ---------------------------------------------------------
//  M, K, C square, the same size n >= 1, finite, symmetric; M diagonal-
//  dominant enough to be positive definite (checked: positive definite);
//  actuator parameters finite > 0 (a2 >= 0), per_storey >= 1, capacity > 0;
//  h finite > 0; duration finite > 0; noise standard deviations >= 0.
// @throws adastab::DimensionError, adastab::InvalidArgument as above; the
//         loader: InvalidArgument ("file") for a missing or malformed file.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <string>

#include "adastab/estimate/kalman.hpp"
#include "adastab/identify/shear_building_fit.hpp"
#include "adastab/io/ground_motion.hpp"
#include "adastab/simulate/linear_plant.hpp"
#include "adastab/simulate/loop.hpp"

namespace adastab {
namespace plants {

/// Eq. (5.36)-(5.37) and the capacity quoted with them.
struct HydraulicActuatorParameters {
  double a1 = 5.813e9;        ///< [N m^-1 s^-1]
  double a2 = 5.464e7;        ///< [N m^-1] (multiplies the drift velocity: a2 d' in N/s)
  double a3 = 1.621e3;        ///< [s^-1]
  int per_storey = 6;         ///< actuators per storey acting as one (Sec. 5.2)
  double capacity = 897.0e3;  ///< per actuator [N]
  /// f_a / (u - d) at rest [N/m] per actuator.
  double static_gain() const noexcept { return a1 / a3; }
  /// @throws InvalidArgument.
  void validate() const;
};

/// Z1 of (5.39): (Z1 q)_k = q_k - q_{k-1}, q_0 = 0 (inter-storey drift).
template <typename Scalar = double>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> drift_operator(Eigen::Index n);

/// Z2 = Z1' of (5.42): the storey forces on the floors, f = 6 Z2 f_a.
template <typename Scalar = double>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> storey_force_operator(Eigen::Index n);

/// The SM with actuators and accelerometers (see the header comment).
template <typename Scalar = double>
struct Building20Model {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  Matrix M, K, C;  ///< n x n (n = 20 for the building)
  HydraulicActuatorParameters actuator;
  /// Unit of the actuator-force states [N]: x_f = f_a / force_unit. Default
  /// 1e6 (MN, see the header); 1 = the thesis' N.
  double force_unit = 1.0e6;
  std::string source;  ///< where the matrices come from

  Eigen::Index floors() const noexcept { return K.rows(); }
  Eigen::Index states() const noexcept { return 3 * K.rows(); }

  /// @throws DimensionError, InvalidArgument.
  void validate() const;

  /// A of (5.44). @throws as validate().
  Matrix A() const;
  /// B of (5.44): the stroke commands. @throws as validate().
  Matrix B() const;
  /// Bz for z = x_g'' (header: minus the thesis' +1 for x_e = -x_g).
  Matrix Bz() const;
  /// C of (5.44): absolute floor accelerations. @throws as validate().
  Matrix Cy() const;

  /// Q of (5.49): blkdiag(K/2, M/2, 0).
  Matrix energy_weight() const;
  /// R of (5.50): r I (r = 5e6 in the thesis). @throws InvalidArgument (r <= 0).
  Matrix control_weight(Scalar r = Scalar(5e6)) const;

  /// The SM as an engine plant: exact ZOH/FOH steps, y = absolute accelerations.
  simulate::LinearPlant<Scalar> linear_plant() const;

  /// Kalman design data of (5.45)-(5.48) at sample time h (W = 1e-6 I, V = I).
  /// @throws InvalidArgument (h).
  estimate::KalmanModel<Scalar> kalman_model(Scalar h = Scalar(0.01)) const;

  /// Undamped natural frequencies of (K, M) [Hz], ascending.
  Vector natural_frequencies_hz() const;
};

/// SM from identified shear-building parameters (5.34). @throws as validate().
template <typename Scalar>
Building20Model<Scalar> model_from_shear_building(const identify::ShearBuildingParameters<Scalar>& p,
                                                  const HydraulicActuatorParameters& actuator = {},
                                                  std::string source = "identified shear building");

/// Storey values p_j back from a tridiagonal storey-chain matrix (the
/// inverse of identify::storey_chain_matrix): p_n = A_nn, p_j = -A_{j-1,j}.
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, 1> storey_values(const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& A);

/// The thesis author's 20-DOF matrices (data/benchmark20/wasilewski_20dof_model).
/// @throws InvalidArgument ("file"), DimensionError (not square / sizes differ).
Building20Model<double> load_wasilewski_sm(const std::string& dir, const HydraulicActuatorParameters& actuator = {});

/// Sensors of Sec. 5.2 (idealised accelerometers, one-sample delay).
struct Building20SensorOptions {
  double h = 0.01;                    ///< sampling period = control period [s]
  bool one_sample_delay = true;       ///< tau = h
  double accelerometer_noise_std = 0; ///< floor accelerometers [m/s^2] (thesis: none)
  double ground_noise_std = 0;        ///< ground accelerometer [m/s^2]
  std::uint64_t seed = 1;
};

/// LoopOptions of a building run: h, [0, duration], the delay and noise of the
/// sensors, Q = energy_weight() (J_x of (5.58)) and R = I (so E_u = ||u||_2^2).
/// @throws InvalidArgument.
template <typename Scalar>
simulate::LoopOptions<Scalar> building20_loop_options(const Building20Model<Scalar>& sm, Scalar duration,
                                                      const Building20SensorOptions& s = {});

/// The thesis' four excitations (Sec. 5.2, Table 5.6) by name:
///   "el_centro" 50 s, "kobe" 40 s (data/earthquakes/, the thesis author's files);
///   "sine" 15 s at rm_frequencies_hz(0); "polyharmonic" 40 s at the first ten
///   entries of rm_frequencies_hz; both with the amplitudes of El Centro's
///   amplitude spectrum at those frequencies (io::spectrum_matched_polyharmonic).
/// duration 0 = the thesis' T_f. @throws InvalidArgument (unknown name, too
/// few frequencies, bad h or duration, a record error).
io::SampledGroundMotion building20_excitation(const std::string& scenario, const std::string& earthquakes_dir,
                                              const Eigen::VectorXd& rm_frequencies_hz, double h = 0.01,
                                              double duration = 0.0);

}  // namespace plants
}  // namespace adastab

#include "adastab/plants/building20_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace plants {
extern template Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic> drift_operator<double>(Eigen::Index);
extern template Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic> storey_force_operator<double>(Eigen::Index);
extern template struct Building20Model<double>;
extern template Building20Model<double> model_from_shear_building<double>(
    const identify::ShearBuildingParameters<double>&, const HydraulicActuatorParameters&, std::string);
extern template Eigen::Matrix<double, Eigen::Dynamic, 1> storey_values<double>(
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>&);
extern template simulate::LoopOptions<double> building20_loop_options<double>(const Building20Model<double>&, double,
                                                                              const Building20SensorOptions&);
}  // namespace plants
}  // namespace adastab
