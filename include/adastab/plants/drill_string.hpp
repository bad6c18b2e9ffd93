// adastab/plants/drill_string.hpp -- the drill-string plant of thesis Sec. 5.1
// (4 rigid bodies + DC motor, stick-slip friction at the bit), its scenarios,
// the controller design settings, the metrics and the thesis' own figures.
//
// Model (Sec. 5.1, "Model description"; docs/plant_drill_string.md):
//   M q'' + C q' + K q = -F_frict T_F(t, phi3') + F_DC T_D           (5.2)
//   T_D' = -(K_e^2/L) phi0' - (R_DC/L) T_D + (K_e/L) u               (5.3)
//   x = [phi0..phi3, phi0'..phi3', T_D]  (9 states, Eq. (5.5))
//   x' = A x + B u + Bz T_F                                          (5.4)-(5.8)
// with M = diag(I0..I3), K and C the chain matrices of the springs k1..k3 and
// dampers c1..c3 (k_i, c_i between bodies i-1 and i), Bz = -e_{4+b}/I_b for
// a friction acting on body b (b = 3, the bit: Eq. (5.8); b = 2 for the
// second friction of Eq. (5.31)).
//
// Friction, Eq. (5.1): a function of the body's angular velocity only (the
// applied torque does not enter (5.1): the stick band is a steep linear ramp,
// not a Karnopp stick switch). It is continuous (C0) everywhere, piecewise
// smooth, with slope jumps at |w| = w_c; in the stick band its slope is
// about T_B / w_c = 2e6..3e6 N m s/rad, i.e. a plant eigenvalue near -2.6e6
// 1/s (docs/interpretations.md#stiff-friction): integrate between samples with a stiff method
// (CVODE BDF) using jacobian(); kink_functions() give root functions for the
// slope jumps and event_times() the parameter switches.
//
// Error coordinates (Eqs. (5.10)-(5.19)) around the reference motion at the
// desired speed w_d:
//   x_d(t) = [w_d t, w_d t + xi1, w_d t + xi2, w_d t + xi3, w_d x4, T_ref_sum],
//   u_d = (R_DC T_ref_sum + K_e^2 w_d) / K_e,
//   xi per Eq. (5.14) with docs/interpretations.md#lqg-and-drill-string-misprints (xi3 numerator
//   k1 k2 + k2 k3 + k3 k1), generalised to any friction bodies (Eq. (5.32)),
//   T_ref_j = T_j(t = 0, w_d) (the friction of the first phase; Table 5.3's two
//   stages give the same T(w_d) to 3e-6 N m, as the thesis intends),
//   eps = x - x_d(t), u_eps = u - u_d, z_j = T^eps_j = T_j(t, w_d + eps_{4+b_j})
//   + noise_j(t) - T_ref_j (Eq. (5.19)), and EXACTLY (no linearisation):
//   eps' = A eps + B u_eps + Bz z(t, eps)                              (5.16)
// The controller measures the full error state (C = I_9, Eq. (5.23) L = I)
// and the disturbance samples z(t_i) (Sec. 5.1: "both the error state and
// the friction torque are directly measurable"); for the AR-LQR design z is
// treated as a pure time signal (5.21); the LQG treats it as white process
// noise of variance W through Bz (Eq. (5.23)).
//
// Everything throws adastab::InvalidArgument (or NotWellPosedError for an
// operating point outside the voltage limits, DimensionError for sizes) with
// the argument named, e.g. "params.I[3] must be finite and > 0".
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace adastab {
namespace plants {

// ---------------------------------------------------------------------------
// Parameters (Table 5.1) and voltage limits (Sec. 5.1, "u_min = -200 V").
// ---------------------------------------------------------------------------

/// Mechanical and electrical parameters of the drill string, Table 5.1.
template <typename Scalar = double>
struct DrillStringParameters {
  Scalar R_dc = Scalar(0.472);                 ///< motor resistance [Ohm]
  Scalar L = Scalar(7.85e-3);                  ///< motor inductance [H]
  Scalar K_e = Scalar(4.9);                    ///< motor constant [N m / A] = [V s / rad]
  /// Moments of inertia I0 (motor coupling), I1, I2, I3 (bit) [kg m^2].
  std::array<Scalar, 4> I{{Scalar(5.56e-2), Scalar(1e-1), Scalar(1e-1), Scalar(1.2114)}};
  /// Torsional stiffnesses k1..k3 (k_i between bodies i-1 and i) [N m / rad].
  std::array<Scalar, 3> k{{Scalar(200), Scalar(200), Scalar(200)}};
  /// Torsional damping c1..c3 (c_i between bodies i-1 and i) [N m s / rad].
  std::array<Scalar, 3> c{{Scalar(1), Scalar(1), Scalar(1)}};
  Scalar u_min = Scalar(-200);                 ///< lower voltage limit [V]
  Scalar u_max = Scalar(200);                  ///< upper voltage limit [V]

  /// @throws InvalidArgument naming the member ("params.I[2]", ...): R_dc, L,
  ///   K_e, I_i, k_i must be finite and > 0; c_i finite and >= 0; u_min <
  ///   u_max, both finite.
  void validate(const std::string& prefix = "params") const;
};

// ---------------------------------------------------------------------------
// Friction, Eq. (5.1).
// ---------------------------------------------------------------------------

/// Parameters of the friction model (5.1).
template <typename Scalar = double>
struct FrictionParameters {
  Scalar T_C;      ///< Coulomb friction torque [N m]
  Scalar T_B;      ///< static (breakaway) friction torque [N m]
  Scalar c_v;      ///< steepness of the Stribeck decay [s / rad]
  Scalar f_T;      ///< viscous friction coefficient [N m s / rad]
  Scalar omega_c;  ///< half-width of the stick band [rad / s]

  /// @throws InvalidArgument naming the member: T_C, T_B, c_v, f_T finite and
  ///   >= 0; omega_c finite and > 0 (the stick band divides by it).
  void validate(const std::string& prefix = "friction") const;
};

/// Which branch of Eq. (5.1) applies: Stick for |w| < w_c, Slip otherwise.
enum class FrictionBranch { Stick, Slip };

template <typename Scalar>
FrictionBranch friction_branch(const FrictionParameters<Scalar>& p, Scalar omega);

/// Friction torque of Eq. (5.1) at angular velocity `omega` [rad/s]:
///   |w| >= w_c: (T_C + (T_B - T_C) exp(-c_v |w|)) sign(w) + f_T w,
///   |w| <  w_c: (w / w_c) (T_C + (T_B - T_C) exp(-c_v w_c) + f_T w_c).
/// Continuous at |w| = w_c (the stick ramp ends on the slip curve) and odd.
/// No argument checks (called inside the right-hand side): validate() the
/// parameters once.
template <typename Scalar>
Scalar friction_torque(const FrictionParameters<Scalar>& p, Scalar omega);

/// dT_F/dw of Eq. (5.1) (even in w). Slip: -c_v (T_B - T_C) exp(-c_v|w|) + f_T;
/// stick: T_F(w_c) / w_c. At |w| = w_c exactly the slip value (the branch
/// (5.1) assigns there); the derivative jumps across |w| = w_c.
template <typename Scalar>
Scalar friction_torque_slope(const FrictionParameters<Scalar>& p, Scalar omega);

/// The friction parameter sets of Sec. 5.1.
/// Table 5.3, first stage (t in [0, 1) s): T_C 200, T_B 210, c_v 0.05, f_T 0.001, w_c 1e-4.
template <typename Scalar = double>
FrictionParameters<Scalar> table_5_3_first_stage();
/// Table 5.3, second stage (t in [1, 9) s): T_C 45, T_B 310.5518, rest as first stage.
template <typename Scalar = double>
FrictionParameters<Scalar> table_5_3_second_stage();
/// Table 5.4, T1 (on the bit, body 3): T_C 60, T_B 200.
template <typename Scalar = double>
FrictionParameters<Scalar> table_5_4_T1();
/// Table 5.4, T2 (on body 2): T_C 100, T_B 160.
template <typename Scalar = double>
FrictionParameters<Scalar> table_5_4_T2();
/// Scenario 1 (Table 5.2 is missing from the thesis text): the first stage
/// of Table 5.3 (docs/interpretations.md#missing-table-5-2).
template <typename Scalar = double>
FrictionParameters<Scalar> single_friction_parameters();

/// One phase of a friction schedule: parameters valid from t_start on.
template <typename Scalar = double>
struct FrictionPhase {
  Scalar t_start;
  FrictionParameters<Scalar> params;
};

/// One friction torque acting on one body: a piecewise-constant parameter
/// schedule (right-continuous: at t = t_start the new phase applies) and an
/// optional additive noise.
///
/// Noise (Sec. 5.1, "single friction with a noise"): zero-mean UNIFORM noise
/// of variance g [N^2 m^2] added to the friction torque -- it acts on the
/// body and is part of the measured friction. Held constant over `noise_hold`
/// seconds (a new value at every t = k noise_hold; choose noise_hold = h or a
/// multiple so that its jumps fall on sampling instants, where the engine
/// restarts the integrator anyway). Counter-based (splitmix64 of seed and k):
/// the value at t does not depend on the order of evaluation, so an adaptive
/// integrator may step back and forth, and the same seed gives the same
/// sequence on every platform. Amplitude: uniform on [-sqrt(3 g), sqrt(3 g)].
template <typename Scalar = double>
struct FrictionChannel {
  std::string name;                               ///< e.g. "T_F", "T1", "T2"
  int body = 3;                                   ///< 0..3; 3 is the bit
  std::vector<FrictionPhase<Scalar>> schedule;    ///< first phase starts at 0
  Scalar noise_variance = Scalar(0);              ///< g [N^2 m^2]
  Scalar noise_hold = Scalar(0.005);              ///< [s]
  std::uint64_t noise_seed = 1;

  /// Parameters in force at time t (no checks; validate() once).
  const FrictionParameters<Scalar>& params_at(Scalar t) const;

  /// Noise value at time t (0 when noise_variance = 0).
  Scalar noise_at(Scalar t) const;

  /// Friction torque of this channel at time t and body speed omega (Eq. (5.1)
  /// with the phase's parameters) plus the noise.
  Scalar torque(Scalar t, Scalar omega) const { return friction_torque(params_at(t), omega) + noise_at(t); }

  /// @throws InvalidArgument: body not in 0..3, empty schedule, first phase
  ///   not at t = 0, phase starts not strictly increasing or not finite, any
  ///   phase's parameters invalid, noise_variance < 0 or not finite,
  ///   noise_hold <= 0 when noise_variance > 0.
  void validate(const std::string& prefix = "channel") const;
};

// ---------------------------------------------------------------------------
// Linear part, Eqs. (5.2)-(5.8).
// ---------------------------------------------------------------------------

template <typename Scalar>
using DsMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
template <typename Scalar>
using DsVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

/// M = diag(I0, I1, I2, I3) (Eq. (5.2)).
template <typename Scalar>
DsMatrix<Scalar> drill_string_mass_matrix(const DrillStringParameters<Scalar>& p);

/// Chain stiffness matrix of the springs k1..k3 (Eq. (5.2)); singular (the
/// free rotation of the whole string is its null vector [1 1 1 1]').
template <typename Scalar>
DsMatrix<Scalar> drill_string_stiffness_matrix(const DrillStringParameters<Scalar>& p);
/// Chain damping matrix of c1..c3 (Eq. (5.2)).
template <typename Scalar>
DsMatrix<Scalar> drill_string_damping_matrix(const DrillStringParameters<Scalar>& p);

/// State matrix A of Eq. (5.6) (9 x 9). E = [1 0 0 0] picks phi0'.
template <typename Scalar>
DsMatrix<Scalar> drill_string_A(const DrillStringParameters<Scalar>& p);

/// Input matrix B of Eq. (5.7): K_e / L on the motor torque.
template <typename Scalar>
DsVector<Scalar> drill_string_B(const DrillStringParameters<Scalar>& p);

/// Disturbance matrix for frictions on the given bodies, one column per body,
/// column j = -e_{4+b_j} / I_{b_j}: Eq. (5.8) for {3}; Eq. (5.31) for {2, 3}
/// (the printed first column of (5.31) has one zero too many: T2 acts on body
/// 2, row phi2' -- as Eq. (5.32) and the text require).
/// @throws InvalidArgument "bodies" when a body is not in 0..3.
template <typename Scalar>
DsMatrix<Scalar> drill_string_Bz(const DrillStringParameters<Scalar>& p, const std::vector<int>& bodies);

/// Static twist xi_i = phi_i - phi0 (i = 1..3) at the reference motion under
/// constant friction torques T_j on bodies b_j (Eqs. (5.14), (5.32), with
/// docs/interpretations.md#lqg-and-drill-string-misprints): spring i carries the sum of the torques on the bodies
/// beyond it, so xi_i = -sum_{l<=i} (1/k_l) sum_{j: b_j >= l} T_j.
template <typename Scalar>
std::array<Scalar, 3> drill_string_static_twist(const DrillStringParameters<Scalar>& p,
                                                const std::vector<int>& bodies,
                                                const std::vector<Scalar>& torques);

// ---------------------------------------------------------------------------
// Scenarios.
// ---------------------------------------------------------------------------

/// Friction: the channels' torques (Eq. (5.1)), nonlinear in the state.
/// Sinusoid: the spectral sweep of Figs. 5.15-5.16, a torque
/// amplitude sin(2 pi f t) on one body, linear plant (5.4), origin target.
enum class DisturbanceKind { Friction, Sinusoid };

template <typename Scalar = double>
struct DrillStringScenario {
  std::string name;
  std::string description;
  Scalar duration = Scalar(8);       ///< simulated horizon T_F [s]
  Scalar omega_d = Scalar(10);       ///< desired speed [rad/s] (0 in the sweep)
  DisturbanceKind kind = DisturbanceKind::Friction;
  /// Friction channels; their order is the column order of Bz and of z.
  std::vector<FrictionChannel<Scalar>> channels;
  Scalar frequency = Scalar(0);      ///< Sinusoid: f [Hz]
  Scalar amplitude = Scalar(0);      ///< Sinusoid: torque amplitude [N m]
  int sinusoid_body = 3;             ///< Sinusoid: the body it acts on
  /// Physical initial state x(0) (Eq. (5.9): the origin; empty = zero).
  DsVector<Scalar> x0;
  const char* source = "";           ///< where in the thesis
  std::string notes;                 ///< interpretation choices to print

  /// Parameter switch instants inside (0, duration) (the integrator must stop
  /// there; the friction is discontinuous in t at a switch).
  std::vector<Scalar> event_times() const;

  /// @throws InvalidArgument naming the member: duration <= 0, omega_d not
  ///   finite, Friction with no channel or an invalid channel, Sinusoid with
  ///   frequency <= 0, amplitude < 0 or body not in 0..3, x0 not empty and
  ///   not 9 x 1 (DimensionError) or not finite.
  void validate(const std::string& prefix = "scenario") const;
};

/// The scenario names, in the thesis' order (issue 6).
std::vector<std::string> drill_string_scenario_names();

/// The thesis' drill-string scenarios by name (Sec. 5.1, "Numerical results"):
///  * single_friction: Table 5.2 missing -> Table 5.3 first stage
///    (docs/interpretations.md#missing-table-5-2), w_d = 10 rad/s, x(0) = 0, T_F = 8 s.
///  * noise_1, noise_200: the same plus uniform noise of variance g = 1 and
///    200 N^2 m^2 added to the friction torque (held over noise_hold = 5 ms),
///    T_F = 8 s.
///  * switched_friction: Table 5.3, first stage on [0, 1) s, second stage from
///    1 s, T_F = 9 s.
///  * two_frictions: Table 5.4, z = [T2 (body 2), T1 (body 3)] in the order of
///    Eq. (5.30); T_F not stated in the thesis -> 8 s (as scenario 1).
/// @throws InvalidArgument "name" for an unknown name (the message lists the
///   valid ones).
template <typename Scalar = double>
DrillStringScenario<Scalar> drill_string_scenario(const std::string& name, std::uint64_t noise_seed = 1);

// ---------------------------------------------------------------------------
// Spectral sweep (Figs. 5.15-5.16).
// ---------------------------------------------------------------------------

/// Sweep of a sinusoidal torque at the bit over f in [f_min, f_max] Hz; the
/// plant is the linear model (5.4) steered to the origin (w_d = 0). The
/// amplitude is not stated in the thesis: 1 N m by default (the LQG's response
/// is linear in it; the AR-LQR's is too as long as the voltage does not
/// saturate). The grid is not stated: 30 log-spaced points by default.
/// Each run settles for max(settle_time_min, settle_periods / f) and then
/// measures over an integer number of periods, at least measure_periods_min
/// and at least measure_time_min seconds.
template <typename Scalar = double>
struct SpectralSweep {
  Scalar f_min = Scalar(0.1);
  Scalar f_max = Scalar(20);
  int points = 30;
  bool log_spacing = true;
  Scalar amplitude = Scalar(1);        ///< [N m]
  int body = 3;                        ///< the disturbed body (the bit)
  Scalar settle_time_min = Scalar(5);  ///< [s]
  int settle_periods = 3;
  Scalar measure_time_min = Scalar(2); ///< [s]
  int measure_periods_min = 4;

  /// @throws InvalidArgument naming the member: 0 < f_min <= f_max finite,
  ///   points >= 1 (== 1 only when f_min == f_max), amplitude >= 0, body in
  ///   0..3, settle_time_min >= 0, settle_periods >= 0, measure_time_min >= 0,
  ///   measure_periods_min >= 1.
  void validate(const std::string& prefix = "sweep") const;

  /// The frequency grid [Hz] (validates first).
  std::vector<Scalar> frequencies() const;
  Scalar settle_time(Scalar f) const;
  /// An integer number of periods (so that a least-squares sine fit over it is
  /// unbiased by the window).
  Scalar measure_time(Scalar f) const;
  Scalar duration(Scalar f) const { return settle_time(f) + measure_time(f); }
  /// The disturbance torque amplitude sin(2 pi f t) [N m].
  Scalar disturbance(Scalar f, Scalar t) const;
};

/// The sweep run at frequency f as a scenario (kind Sinusoid, w_d = 0,
/// x(0) = 0, duration sweep.duration(f)).
/// @throws InvalidArgument from sweep.validate() or "f" (<= 0 / not finite).
template <typename Scalar>
DrillStringScenario<Scalar> spectral_sweep_scenario(const SpectralSweep<Scalar>& sweep, Scalar f);

/// Steady-state amplitude of a sampled signal y(t) at frequency f: least-
/// squares fit of y ~ c0 + a sin(2 pi f t) + b cos(2 pi f t) over the samples
/// with t >= t_from (an offset is fitted because the free rotation makes the
/// absolute angles drift to a constant); returns sqrt(a^2 + b^2).
/// @throws DimensionError when t and y differ in size; InvalidArgument "f"
///   (<= 0), "t" (fewer than 3 samples at or after t_from, or not finite), "y"
///   (not finite).
template <typename Scalar>
Scalar steady_state_amplitude(const Eigen::Ref<const DsVector<Scalar>>& t, const Eigen::Ref<const DsVector<Scalar>>& y,
                              Scalar f, Scalar t_from);

// ---------------------------------------------------------------------------
// Controller design settings (Sec. 5.1, Eqs. (5.28)-(5.29) and the text).
// ---------------------------------------------------------------------------

/// Q = blkdiag(I_8, 0), R = 1e-4 (Eq. (5.28)); LQG V = 5.5 I_9 (measurement
/// noise), W = 1 (process noise through Bz; W I for several channels)
/// (Eq. (5.29)); AR-LQR n_max = 3, S = 220, S_min = 40, h = 0.005 s, i_T = 300.
template <typename Scalar = double>
struct DrillStringDesign {
  DsMatrix<Scalar> Q;   ///< 9 x 9
  DsMatrix<Scalar> R;   ///< 1 x 1
  DsMatrix<Scalar> V;   ///< 9 x 9 (LQG measurement noise covariance)
  DsMatrix<Scalar> W;   ///< n_d x n_d (LQG process noise covariance)
  Scalar h = Scalar(0.005);
  int n_max = 3;
  int S = 220;
  int S_min = 40;
  int i_T = 300;
};

/// The thesis' design for `disturbances` friction channels (1, or 2 for
/// two_frictions). @throws InvalidArgument "disturbances" (< 1).
template <typename Scalar = double>
DrillStringDesign<Scalar> thesis_design(Eigen::Index disturbances = 1);

// ---------------------------------------------------------------------------
// Metrics (Eqs. (5.26)-(5.27)).
// ---------------------------------------------------------------------------

/// J_x = int_0^t eps' Q_x eps ds (Eq. (5.26), Q_x = the Q of Eq. (5.28));
/// E_u = int_0^t u^2 / R_DC ds (Eq. (5.27)) with the ABSOLUTE voltage
/// u = u_eps + u_offset (u_offset = u_d): the thesis' E_u ~ 8e4 J over 8 s is
/// u_d^2 / R_DC T_F = 68.85^2 / 0.472 * 8 = 8.03e4 J plus the transient.
/// The engine computes the integrals; the rates are given here.
template <typename Scalar = double>
struct DrillStringMetricWeights {
  DsMatrix<Scalar> Q_x;
  Scalar R_dc;
  Scalar u_offset;

  Scalar J_x_rate(const Eigen::Ref<const DsVector<Scalar>>& eps) const;
  Scalar E_u_rate(Scalar u_eps) const;
};

// ---------------------------------------------------------------------------
// The plant.
// ---------------------------------------------------------------------------

/// The drill string under one scenario, in error coordinates (Eq. (5.16)).
/// Input: u_eps = u - u_d (the controller's output); the voltage limits in
/// these coordinates are [u_min - u_d, u_max - u_d] (docs/interpretations.md#lqg-and-drill-string-misprints:
/// the ABSOLUTE voltage is clipped to [-200, 200] V).
/// rhs(), jacobian(), disturbance(), noise(), kink_functions() do not allocate.
///
/// Piecewise-constant-in-time pieces (the friction phase of a schedule, the
/// held noise) are discontinuous at sampling instants / switch instants. The
/// time-based overloads are right-continuous there, which is what a sampled
/// measurement at t_k needs; but an implicit integrator of [t_k, t_{k+1}]
/// evaluates f at t_{k+1} itself. For exact interval semantics a loop should
///  * hold the noise as an input: sample noise(t_k) and pass it, held, to the
///    noise-taking rhs()/disturbance() overloads;
///  * switch the phase by an event: integrate with frozen_at(0) and swap to
///    frozen_at(t_s) at the switch instant t_s (event_times()).
template <typename Scalar = double>
class DrillStringPlant {
 public:
  using Vector = DsVector<Scalar>;
  using Matrix = DsMatrix<Scalar>;

  /// @throws InvalidArgument from params.validate() / scenario.validate();
  ///   NotWellPosedError "scenario.omega_d" when u_d lies outside
  ///   [u_min, u_max] (the reference motion cannot be held).
  DrillStringPlant(const DrillStringParameters<Scalar>& params, const DrillStringScenario<Scalar>& scenario);

  static constexpr Eigen::Index kStates = 9;
  Eigen::Index state_size() const { return 9; }
  Eigen::Index input_size() const { return 1; }
  /// Number of disturbance channels (columns of Bz).
  Eigen::Index disturbance_size() const { return Bz_.cols(); }
  /// True for the sweep (f = A x + B u + Bz z(t)); false with friction.
  bool is_linear() const { return s_.kind == DisturbanceKind::Sinusoid; }

  const DrillStringParameters<Scalar>& parameters() const { return p_; }
  const DrillStringScenario<Scalar>& scenario() const { return s_; }
  /// Bodies the disturbance channels act on (column order of Bz).
  const std::vector<int>& disturbance_bodies() const { return bodies_; }

  /// Eq. (5.6), (5.7), (5.8)/(5.31); C = I_9 (Eq. (5.23): the error state is
  /// measured).
  const Matrix& A() const { return A_; }
  const Vector& B() const { return B_; }
  const Matrix& Bz() const { return Bz_; }
  Matrix C() const;

  /// Operating point: u_d (Eq. (5.13)), T_ref_j = T_j(0, w_d), xi (Eq. (5.14)/(5.32)).
  Scalar u_d() const { return u_d_; }
  const Vector& reference_friction() const { return T_ref_; }
  const std::array<Scalar, 3>& static_twist() const { return xi_; }
  Scalar omega_d() const { return s_.omega_d; }

  /// x_d(t) of Eq. (5.13).
  Vector reference_state(Scalar t) const;
  /// x_d'(t) = [w_d 1_4; 0_5] (Eq. (5.11), garbled in print).
  Vector reference_rate() const;
  Vector to_error(Scalar t, const Eigen::Ref<const Vector>& x) const;
  Vector to_physical(Scalar t, const Eigen::Ref<const Vector>& eps) const;
  /// eps(0) = x(0) - x_d(0); Eq. (5.18) for x(0) = 0.
  Vector initial_error_state() const;

  /// Control limits for u_eps: [u_min - u_d, u_max - u_d].
  Scalar u_eps_min() const { return p_.u_min - u_d_; }
  Scalar u_eps_max() const { return p_.u_max - u_d_; }
  Scalar absolute_voltage(Scalar u_eps) const { return u_eps + u_d_; }

  /// Simulation horizon and the switch instants the integrator must stop at.
  Scalar duration() const { return s_.duration; }
  std::vector<Scalar> event_times() const { return s_.event_times(); }

  /// Angular velocity of disturbance channel j's body [rad/s].
  Scalar channel_speed(Eigen::Index j, const Eigen::Ref<const Vector>& eps) const;

  /// The disturbance z(t, eps) (size disturbance_size()): friction:
  /// z_j = T_j(t, w_d + eps_{4+b_j}) + noise_j(t) - T_ref_j (Eq. (5.19));
  /// sweep: z = amplitude sin(2 pi f t). This is what the controller measures.
  void disturbance(Scalar t, const Eigen::Ref<const Vector>& eps, Eigen::Ref<Vector> z) const;
  /// As above with the noise values supplied by the caller (size
  /// disturbance_size(); the channels' own generators are not used). For a
  /// loop that holds the noise as a zero-order-held input over each sampling
  /// interval (see noise()).
  void disturbance(Scalar t, const Eigen::Ref<const Vector>& eps, const Eigen::Ref<const Vector>& noise,
                   Eigen::Ref<Vector> z) const;

  /// The channels' noise values at t (size disturbance_size(); 0 for a
  /// noise-free channel): held over [k hold, (k+1) hold). Sampled at t_k and
  /// held by the loop, then passed to the noise-taking rhs()/disturbance(),
  /// the step [t_k, t_k + h] sees one value throughout -- with the
  /// time-based overloads an implicit integrator that evaluates f at the
  /// right end t_{k+1} would see the next period's value there.
  void noise(Scalar t, Eigen::Ref<Vector> w) const;

  /// eps' = A eps + B u_eps + Bz z(t, eps) (Eq. (5.16), exact).
  void rhs(Scalar t, const Eigen::Ref<const Vector>& eps, Scalar u_eps, Eigen::Ref<Vector> eps_dot) const;
  /// Vector-input overload (u_eps of size 1).
  void rhs(Scalar t, const Eigen::Ref<const Vector>& eps, const Eigen::Ref<const Vector>& u_eps,
           Eigen::Ref<Vector> eps_dot) const;
  /// With caller-supplied noise values (size disturbance_size()), see noise().
  void rhs(Scalar t, const Eigen::Ref<const Vector>& eps, Scalar u_eps, const Eigen::Ref<const Vector>& noise,
           Eigen::Ref<Vector> eps_dot) const;

  /// A copy whose friction parameters are, for all t, those in force at
  /// `t_phase` (reference motion, u_d, T_ref unchanged; no event times).
  /// For a loop that switches the friction by a parameter-change event at the
  /// switch instant: integrate [t_k, t_{k+1}] with the phase of t_k even where
  /// the integrator evaluates f at t_{k+1} = the switch instant.
  DrillStringPlant frozen_at(Scalar t_phase) const;

  /// d rhs / d eps = A + sum_j Bz_j T_j'(w_j) e_{4+b_j}' (9 x 9, dense). The
  /// slope T_j' is that of Eq. (5.1) (one-sided slip value at |w| = w_c); the
  /// noise does not depend on the state. d rhs / d u_eps = B.
  void jacobian(Scalar t, const Eigen::Ref<const Vector>& eps, Eigen::Ref<Matrix> J) const;

  /// Root functions of the slope jumps of Eq. (5.1): for channel j,
  /// g(2j) = w_j - w_c and g(2j+1) = w_j + w_c (w_c of the phase in force).
  /// Size 2 disturbance_size() (0 in the sweep). A stiff integrator may stop at
  /// their zeros instead of stepping over the kink.
  Eigen::Index kink_function_count() const { return is_linear() ? 0 : 2 * disturbance_size(); }
  void kink_functions(Scalar t, const Eigen::Ref<const Vector>& eps, Eigen::Ref<Vector> g) const;

  /// Physical coordinates, Eq. (5.4): x' = A x + B u + Bz T(t, x) with the
  /// absolute voltage u and the full friction torques (no reference subtracted).
  void rhs_physical(Scalar t, const Eigen::Ref<const Vector>& x, Scalar u, Eigen::Ref<Vector> x_dot) const;

  /// Weights of J_x (Eq. (5.26)) and E_u (Eq. (5.27)).
  DrillStringMetricWeights<Scalar> metric_weights() const;

 private:
  Scalar own_noise(Eigen::Index j, Scalar t) const;
  // z_j without the generator's noise, plus `noise`.
  Scalar channel_z(Eigen::Index j, Scalar t, const Eigen::Ref<const Vector>& eps, Scalar noise) const;

  DrillStringParameters<Scalar> p_;
  DrillStringScenario<Scalar> s_;
  std::vector<int> bodies_;
  Matrix A_;
  Vector B_;
  Matrix Bz_;
  Vector T_ref_;
  std::array<Scalar, 3> xi_{};
  Scalar u_d_ = Scalar(0);
  Vector x0_;
};

// ---------------------------------------------------------------------------
// The thesis' own figures (Sec. 5.1), for printing beside measured ones.
// ---------------------------------------------------------------------------

/// One number the thesis reports. `approximate`: the thesis writes "~" or
/// "approximately". Controller names as in issue 6 ("ar_lqr_finite", "lqg").
struct DrillStringThesisFigure {
  const char* scenario;
  const char* controller;
  const char* metric;
  double value;
  bool approximate;
  const char* source;
};

/// Every figure Sec. 5.1 states in its text (there are no result tables; the
/// numbers are in the paragraphs next to the cited figures). The thesis gives
/// no number for ar_lqr_infinite, for LQG with noise or with two frictions.
inline constexpr DrillStringThesisFigure kDrillStringThesisFigures[] = {
    {"single_friction", "ar_lqr_finite", "J_x", 91.73, false, "Sec. 5.1 single friction, text by Fig. 5.4"},
    {"single_friction", "lqg", "J_x", 105.5, false, "Sec. 5.1 single friction, text by Fig. 5.4 (13 % worse)"},
    {"single_friction", "ar_lqr_finite", "E_u", 88000, true, "Sec. 5.1 single friction, text after Fig. 5.4"},
    {"single_friction", "lqg", "E_u", 83000, true, "Sec. 5.1 single friction, text after Fig. 5.4"},
    {"noise_1", "ar_lqr_finite", "J_x", 91.3, false, "Sec. 5.1 noise, Figs. 5.6-5.7 text"},
    {"noise_200", "ar_lqr_finite", "J_x", 101.3, false, "Sec. 5.1 noise, Figs. 5.6-5.7 text"},
    {"switched_friction", "ar_lqr_finite", "J_x", 82.25, false, "Sec. 5.1 varying friction, Fig. 5.10 text"},
    {"switched_friction", "lqg", "J_x", 90.28, false,
     "Sec. 5.1 varying friction, Fig. 5.10 text (LQG does not settle: J_x still growing)"},
    {"switched_friction", "ar_lqr_finite", "E_u", 95300, true, "Sec. 5.1 varying friction, Fig. 5.10 text"},
    {"switched_friction", "lqg", "E_u", 93400, true, "Sec. 5.1 varying friction, Fig. 5.10 text"},
    {"switched_friction", "lqg", "peak_to_peak_eps_phi0_rad", 0.4, false,
     "Sec. 5.1 varying friction, Fig. 5.11 (a): steady peak-to-peak of the error of phi0"},
    {"switched_friction", "lqg", "peak_to_peak_eps_phi3_rad", 0.7, false,
     "Sec. 5.1 varying friction, Fig. 5.11 (b): steady peak-to-peak of the error of phi3"},
    {"two_frictions", "ar_lqr_finite", "J_x", 96.04, false, "Sec. 5.1 two frictions, Fig. 5.13 (a) text"},
    {"two_frictions", "ar_lqr_finite", "max_abs_eps_phi0_rad", 2.4, false,
     "Sec. 5.1 two frictions, Fig. 5.14 (a) text (peak near t = 0.8 s)"},
    {"all", "ar_lqr_finite", "update_time_mean_us", 259, true,
     "Sec. 5.1 settings paragraph: 0.000259 s per call on a PC"},
};

/// The thesis figure for (scenario, controller, metric), or nullptr.
const DrillStringThesisFigure* find_drill_string_thesis_figure(std::string_view scenario, std::string_view controller,
                                                               std::string_view metric);

}  // namespace plants
}  // namespace adastab

#include "adastab/plants/drill_string_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace plants {
extern template struct DrillStringParameters<double>;
extern template struct FrictionParameters<double>;
extern template FrictionBranch friction_branch<double>(const FrictionParameters<double>&, double);
extern template double friction_torque<double>(const FrictionParameters<double>&, double);
extern template double friction_torque_slope<double>(const FrictionParameters<double>&, double);
extern template FrictionParameters<double> table_5_3_first_stage<double>();
extern template FrictionParameters<double> table_5_3_second_stage<double>();
extern template FrictionParameters<double> table_5_4_T1<double>();
extern template FrictionParameters<double> table_5_4_T2<double>();
extern template FrictionParameters<double> single_friction_parameters<double>();
extern template struct FrictionChannel<double>;
extern template DsMatrix<double> drill_string_mass_matrix<double>(const DrillStringParameters<double>&);
extern template DsMatrix<double> drill_string_stiffness_matrix<double>(const DrillStringParameters<double>&);
extern template DsMatrix<double> drill_string_damping_matrix<double>(const DrillStringParameters<double>&);
extern template DsMatrix<double> drill_string_A<double>(const DrillStringParameters<double>&);
extern template DsVector<double> drill_string_B<double>(const DrillStringParameters<double>&);
extern template DsMatrix<double> drill_string_Bz<double>(const DrillStringParameters<double>&, const std::vector<int>&);
extern template std::array<double, 3> drill_string_static_twist<double>(const DrillStringParameters<double>&,
                                                                        const std::vector<int>&,
                                                                        const std::vector<double>&);
extern template struct DrillStringScenario<double>;
extern template DrillStringScenario<double> drill_string_scenario<double>(const std::string&, std::uint64_t);
extern template struct SpectralSweep<double>;
extern template DrillStringScenario<double> spectral_sweep_scenario<double>(const SpectralSweep<double>&, double);
extern template double steady_state_amplitude<double>(const Eigen::Ref<const DsVector<double>>&,
                                                      const Eigen::Ref<const DsVector<double>>&, double, double);
extern template DrillStringDesign<double> thesis_design<double>(Eigen::Index);
extern template struct DrillStringMetricWeights<double>;
extern template class DrillStringPlant<double>;
}  // namespace plants
}  // namespace adastab
