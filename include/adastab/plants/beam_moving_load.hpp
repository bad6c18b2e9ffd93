// adastab/plants/beam_moving_load.hpp -- the simply supported beam under a
// moving load with four semi-active supports (thesis Sec. 5.3, Table 5.12,
// Eqs. (5.59)-(5.94), Tables 5.13-5.14). Engine-independent: this header gives
// the matrices, the load input, the load motions and the thesis' figures; the
// simulation loop lives in adastab/simulate/.
//
// Model (Eqs. (5.62)-(5.79))
// --------------------------
// Euler-Bernoulli beam, linear density mu, flexural rigidity EI, length L,
// pinned at both ends, supports j = 1..m at a_j = f_j L (spring k, damper
// c_j(u_j) in [c_min, c_max], Eq. (5.59): c_j = (c_max - c_min)/2 u_j +
// (c_max + c_min)/2, u_j in [-1, 1]) and a point force -P at the load
// position s(t). Galerkin with the sine basis of Eq. (5.64),
//     w(xi, t) = (2/L) sum_{l=1..n} V_l(t) sin(l pi xi / L),
// gives (Eq. (5.71)) mu V'' + K V + C(u) V' = -P phi(s), phi_l(s) = sin(l pi s / L),
//     K = EI pi^4/L^4 H^4 + (2k/L) sum_j G_j,   G_j = phi(a_j) phi(a_j)'  (5.72), (5.76)
//     C(u) = (2/L) sum_j c_j(u_j) G_j + C_s,   C_s = diag(2 zeta omega_l mu)  (structural;
//            the thesis has none, zeta = 0 by default)
// and with x = [V; V'] (2n states) the bilinear form the Lyapunov switching
// law uses (Eq. (3.69)/(5.74)),
//     x' = A x + sum_j u_j B_j x + F(s),
// in one of two control units (BeamControlUnits):
//   normalised (thesis Eq. (5.75), default): u_j in [-1, 1],
//     A   = [[0, I], [-K/mu, -((c_max + c_min)/L sum_j G_j + C_s)/mu]],
//     B_j = -(c_max - c_min)/(L mu) [[0, 0], [0, G_j]];
//   physical: u_j = c_j in [c_min, c_max] N s/m,
//     A   = [[0, I], [-K/mu, -C_s/mu]],   B_j = -2/(L mu) [[0, 0], [0, G_j]].
// Both give the same dynamics (A_n + sum u B_n = A_p + sum c(u) B_p).
// Load input (Eq. (5.77)): F(s) = P b(s), b(s) = [0; -(1/mu) phi(s)] for
// 0 <= s < L, and 0 off the beam (Eq. (5.68); docs/interpretations.md#moving-load-model: the load
// has left at s >= L). In the disturbance-model form of Sec. 3.4 the forcing
// is B_z z with z = C_z x_z from identify::MovingLoadModel (Eq. (5.89) with
// note 19's fix), gamma = [s, v]: B_z = I (2n x 2n) for its `full` output,
// B_z = [0; I] (2n x n) for its `modal` output.
// Natural frequencies of the bare beam: omega_l = (l pi / L)^2 sqrt(EI / mu).
//
// Cost (Eqs. (5.61), (5.70), (5.78)-(5.79))
// ----------------------------------------
// Q = (2/L) blkdiag(I_n, 0_n), so x'Qx = int_0^L w^2 dxi and
// J = int_0^Tf x'Qx dt = int int w^2 dxi dt (Eqs. (5.70)/(5.78)). Eq. (5.61)
// carries an extra factor 1/2 that (5.70) drops; the thesis reports only
// ratios (Table 5.14), where the factor cancels. We use (5.78).
//
// Support positions (docs/interpretations.md#beam-support-positions; docs/plant_beam.md)
// ------------------------------------------------------------
// Table 5.12 lists a_1..a_4 = 0.205 L (a transcription error: the thesis'
// figures show four different controls, coincident supports would give four
// identical ones). Note 18's reading 0.2/0.4/0.6/0.8 L puts every support on
// a node of mode 5 (sin(5 pi 0.2 j) = 0): mode 5 is then neither damped nor
// controlled, A + sum u0_j B_j is not Hurwitz for any u0 and Assumption 3.5
// of the Lyapunov switching law fails. Default here: SupportLayout::staggered,
// a_j = 0.205 j L = 0.205, 0.41, 0.615, 0.82 L (the table's 0.205 read as the
// spacing): mode l has a node at every support only if 0.205 l is an integer,
// i.e. l = 200, 400, ...; of the first five modes mode 5 is the most weakly
// coupled (max_j |sin(5 pi a_j/L)| = 0.31, against 0.96-0.99 for modes 1-4).
// Both other readings are options (SupportLayout::equidistant,
// SupportLayout::table_literal) and any fractions can be given.
//
// Load motions (Eqs. (5.91)-(5.94), Table 5.13, docs/interpretations.md#beam-horizons-h-and-alpha)
// ------------------------------------------------------------------
// Piecewise constant acceleration; the position is clamped at L once reached
// (the load has left; speed and acceleration are then 0). For L = 120 m:
//   accelerating       s = min(L, 5/6 t^2),                 leaves at 12 s,   Tf = 12 s
//   constant_speed     s = min(L, 13 t),                    leaves at 9.23 s, Tf = L/13 = 9.2308 s
//   decelerating_stop  s = 12 t - 3/5 t^2 (t < 10), L/2,    never leaves,     Tf = 25 s
//   stop_and_go        as above to 10 s, L/2 to 11 s, then
//                      min(L, L/2 + 3/5 (t - 11)^2),        leaves at 21 s,   Tf = 30 s
// The text swaps the horizons of scenarios 2 and 3; Table 5.13 is right (note
// 20). For another L the motions keep their defining physics (acceleration
// 5/3 m/s^2 from rest; 13 m/s; 12 m/s decelerated uniformly to rest at L/2,
// 1 s dwell, the same magnitude of acceleration off the beam), which for L =
// 120 m are exactly Eqs. (5.91)-(5.94); scenarios 1-2 end when the load
// leaves, scenarios 3-4 keep the thesis' 25 s and 30 s.
//
// Preconditions and errors
// ------------------------
// BeamParameters::validate() (called by every constructor): mu, EI, L finite
// > 0; P finite; support_stiffness_ratio finite >= 0; 0 <= c_min < c_max,
// finite; structural_damping_ratio finite >= 0; modes >= 1; at least one
// support, each fraction finite in (0, 1). LoadMotion: L finite > 0, horizon
// finite > 0, segments non-empty, first at t = 0 with s >= 0, increasing
// start times, continuous position, non-negative speed throughout (the last
// segment needs a >= 0). Time arguments must be finite and >= 0; positions
// finite; control vectors of size m, finite; states of size 2n, finite.
// @throws adastab::DimensionError  wrong vector sizes.
// @throws adastab::InvalidArgument everything else above (the message names the
//                                  field, e.g. "BeamParameters::c_max").
#pragma once

#include <Eigen/Dense>
#include <array>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "adastab/identify/parametric.hpp"

namespace adastab {
namespace plants {

/// Where the four supports sit (docs/interpretations.md#beam-support-positions, docs/plant_beam.md).
enum class SupportLayout {
  staggered,     ///< a_j = 0.205 j L (0.205, 0.41, 0.615, 0.82 L) -- default, all modes damped
  equidistant,   ///< a_j = 0.2 j L (note 18's reading); modes 5, 10, ... undamped
  table_literal  ///< a_j = 0.205 L for all j (Table 5.12 as printed)
};

const char* to_string(SupportLayout s) noexcept;

/// Parses "staggered", "equidistant", "table_literal"; throws InvalidArgument("layout").
SupportLayout support_layout_from_string(const std::string& name);

/// The four support positions as fractions a_j / L of the layout.
template <typename Scalar = double>
std::vector<Scalar> support_fractions(SupportLayout layout);

/// Table 5.12 (defaults) plus the modelling options.
template <typename Scalar = double>
struct BeamParameters {
  Scalar mu = Scalar(1.38e3);        ///< linear density [kg/m]
  Scalar EI = Scalar(616e6);         ///< flexural rigidity [N m^2]
  Scalar L = Scalar(120);            ///< length [m]
  Scalar P = Scalar(5000 * 9.81);    ///< load; the force on the beam is -P (downwards for P > 0)
  /// Support spring k = ratio * 48 EI / L^3 (48 EI/L^3: the beam's midspan
  /// stiffness); Table 5.12: 0.05. Stored as a ratio so that it follows EI, L.
  Scalar support_stiffness_ratio = Scalar(0.05);
  Scalar c_min = Scalar(8e3);        ///< minimal damper coefficient [N s/m]
  Scalar c_max = Scalar(8e5);        ///< maximal damper coefficient [N s/m]
  /// Support positions a_j / L (any number >= 1 of supports; the thesis has 4).
  std::vector<Scalar> support_fractions = plants::support_fractions<Scalar>(SupportLayout::staggered);
  Eigen::Index modes = 5;            ///< n sine modes (Eq. (5.71): 5)
  /// Modal structural damping ratio zeta of every mode (the thesis: none).
  Scalar structural_damping_ratio = Scalar(0);

  /// Support spring stiffness k [N/m].
  Scalar support_stiffness() const;
  /// Eq. (5.63): v_crit = (pi / L) sqrt(EI / mu) (17.49 m/s for Table 5.12).
  Scalar critical_speed() const;
  /// Throws InvalidArgument naming the offending field.
  void validate() const;
};

/// Units of the semi-active control (see the header comment).
enum class BeamControlUnits {
  normalised,  ///< u_j in [-1, 1], Eqs. (5.59), (5.75) -- the thesis' form
  physical     ///< u_j = c_j in [c_min, c_max] N s/m
};

/// x' = A x + sum_j u_j B_j x + B_z z, u in [u_min, u_max]; cost int x'Qx dt.
/// The argument list of LyapunovSwitching's constructor.
template <typename Scalar>
struct BilinearPlant {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  Matrix A;
  std::vector<Matrix> B;
  Matrix B_z;
  Vector u_min, u_max;
  Matrix Q;
};

/// The beam's modal model (see the header comment for every equation).
template <typename Scalar = double>
class BeamMovingLoad {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using LoadModel = identify::MovingLoadModel<Scalar>;
  using LoadOutput = typename LoadModel::Output;

  explicit BeamMovingLoad(const BeamParameters<Scalar>& params = BeamParameters<Scalar>());

  const BeamParameters<Scalar>& parameters() const { return p_; }
  Eigen::Index modes() const { return n_; }
  Eigen::Index state_dim() const { return 2 * n_; }
  Eigen::Index supports() const { return m_; }
  /// a_j [m].
  Scalar support_position(Eigen::Index j) const;

  /// phi(xi) = [sin(l pi xi / L)]_{l=1..n} (no off-beam cut; xi finite).
  Vector mode_shapes(Scalar xi) const;
  /// Eq. (5.72): G_j = phi(a_j) phi(a_j)'.
  Matrix G(Eigen::Index j) const;
  /// Bare-beam natural frequencies omega_l = (l pi / L)^2 sqrt(EI/mu) [rad/s].
  const Vector& bare_frequencies() const { return omega_; }

  /// M = mu I (Eq. (5.76)).
  Matrix mass_matrix() const;
  /// K = EI pi^4/L^4 H^4 + (2k/L) sum_j G_j (Eq. (5.76)).
  Matrix stiffness_matrix() const;
  /// C(c) = (2/L) sum_j c_j G_j + C_s for physical damper coefficients c (size m).
  Matrix damping_matrix(const Vector& c) const;
  /// Eq. (5.59): c_j(u_j) for a normalised u (size m). u outside [-1, 1] is
  /// not clipped (the caller's saturation decides).
  Vector damper_coefficients(const Vector& u) const;

  /// A of Eq. (5.75) in the given units.
  Matrix A(BeamControlUnits units = BeamControlUnits::normalised) const;
  /// B_j of Eq. (5.75) (2n x 2n each) in the given units.
  std::vector<Matrix> B(BeamControlUnits units = BeamControlUnits::normalised) const;
  Vector u_min(BeamControlUnits units = BeamControlUnits::normalised) const;
  Vector u_max(BeamControlUnits units = BeamControlUnits::normalised) const;
  /// The thesis' passive comparison "maximal constant control u0 = 1" (= u_max).
  Vector passive_control(BeamControlUnits units = BeamControlUnits::normalised) const { return u_max(units); }

  /// A + sum_j u_j B_j for a NORMALISED u (size m), computed directly from
  /// the damper coefficients (Eq. (5.59)).
  Matrix state_matrix(const Vector& u) const;
  /// max Re lambda(A + sum u_j B_j), normalised u; < 0 iff Hurwitz (Assumption 3.5 for u = u0).
  Scalar spectral_abscissa(const Vector& u) const;
  /// Modes l (1-based) with |sin(l pi a_j / L)| <= tol for every support: not
  /// touched by any support, hence undamped unless structural damping is set.
  std::vector<Eigen::Index> modes_at_support_nodes(
      Scalar tol = Scalar(1e3) * std::numeric_limits<Scalar>::epsilon()) const;

  /// Eq. (5.79): Q = (2/L) blkdiag(I, 0); x'Qx = int_0^L w^2 dxi.
  Matrix Q() const;
  /// x'Qx (the integrand of Eq. (5.78)).
  Scalar running_cost(const Vector& x) const;

  /// b(s) with F(s) = P b(s) (Eq. (5.77)): [0; -(1/mu) phi(s)], zero off the beam.
  Vector load_input(Scalar s) const;
  /// F(s) = P b(s): the forcing vector of Eq. (5.77) for the load at s.
  Vector load_forcing(Scalar s) const;

  /// The moving-load disturbance model of Eqs. (5.82)-(5.90) (note 19's fix)
  /// with this beam's n, L, mu, P. gamma = [s, v] (disturbance_parameters()).
  std::shared_ptr<const LoadModel> disturbance_model(LoadOutput output = LoadOutput::full) const;
  /// B_z matching disturbance_model(output): I (full) or [0; I] (modal).
  Matrix disturbance_input(LoadOutput output = LoadOutput::full) const;
  /// gamma_i = [p_i, v_i] (Sec. 5.3, end of "Parametric identification").
  static Vector disturbance_parameters(Scalar s, Scalar v);

  /// Everything LyapunovSwitching's constructor needs (A, B_j, B_z, limits, Q).
  BilinearPlant<Scalar> bilinear_plant(BeamControlUnits units = BeamControlUnits::normalised,
                                       LoadOutput output = LoadOutput::full) const;

  /// x' = (A + sum u_j B_j) x + F(s), normalised u.
  Vector derivative(const Vector& x, const Vector& u, Scalar s) const;

  /// w(xi) = (2/L) sum_l V_l sin(l pi xi / L) (Eq. (5.64)).
  Scalar deflection(const Vector& x, Scalar xi) const;
  /// dw/dt at xi.
  Scalar deflection_velocity(const Vector& x, Scalar xi) const;
  /// Force each support exerts on the beam, -(k w(a_j) + c_j(u_j) w'(a_j)) [N], normalised u.
  Vector support_forces(const Vector& x, const Vector& u) const;

 private:
  Matrix first_order(const Matrix& K, const Matrix& C) const;
  void check_support(Eigen::Index j) const;
  static void check_position(const char* name, Scalar s);
  void check_state(const Vector& x) const;

  BeamParameters<Scalar> p_;
  Eigen::Index n_ = 0, m_ = 0;
  Matrix Phi_;    // n x m, Phi(l, j) = sin(l pi a_j / L)
  Vector omega_;  // bare-beam frequencies
};

// ---------------------------------------------------------------------------
// Load motions (Eqs. (5.91)-(5.94))
// ---------------------------------------------------------------------------

/// The four thesis scenarios, in the order of Eqs. (5.91)-(5.94).
enum class BeamScenario { accelerating, constant_speed, decelerating_stop, stop_and_go };

const char* to_string(BeamScenario s) noexcept;

std::array<BeamScenario, 4> all_beam_scenarios() noexcept;

/// Parses a scenario name; throws InvalidArgument("scenario") naming the valid ones.
BeamScenario beam_scenario_from_string(const std::string& name);

/// Constant acceleration a from time t0 with position s0 and speed v0.
template <typename Scalar = double>
struct LoadSegment {
  Scalar t0, s0, v0, a;
};

/// Kinematic state of the load at one time.
template <typename Scalar = double>
struct LoadState {
  Scalar position, speed, acceleration;
  bool on_beam;  ///< 0 <= position < L
};

/// A load motion s(t) made of constant-acceleration segments, clamped at L.
template <typename Scalar = double>
class LoadMotion {
 public:
  using Segment = LoadSegment<Scalar>;
  using State = LoadState<Scalar>;

  /// @param segments  first at t0 = 0; see the header comment for the conditions.
  /// @param L         beam length (the load leaves at s >= L)
  /// @param horizon   simulation horizon T_f
  LoadMotion(std::string name, std::vector<Segment> segments, Scalar L, Scalar horizon);

  /// The thesis' motion of Eqs. (5.91)-(5.94) on a beam of length L (exactly
  /// the printed equations for L = 120 m; see the header comment otherwise).
  static LoadMotion thesis(BeamScenario scenario, Scalar L = Scalar(120));

  const std::string& name() const { return name_; }
  Scalar beam_length() const { return L_; }
  /// T_f (Table 5.13).
  Scalar horizon() const { return horizon_; }
  /// First time at which s(t) = L (the load leaves); +inf if it never does.
  Scalar leave_time() const { return leave_; }
  const std::vector<Segment>& segments() const { return seg_; }
  /// Times in (0, horizon] where the acceleration jumps (segment starts and
  /// the leave time): an integrator should stop there.
  std::vector<Scalar> breakpoints() const;

  State state(Scalar t) const;
  Scalar position(Scalar t) const { return state(t).position; }
  Scalar speed(Scalar t) const { return state(t).speed; }
  Scalar acceleration(Scalar t) const { return state(t).acceleration; }
  bool on_beam(Scalar t) const { return state(t).on_beam; }
  /// max_t v(t) over [0, horizon] (Table 5.13's "maximal velocity").
  Scalar max_speed() const;

 private:
  // Time tau >= 0 after the segment start at which s0 + v0 tau + a tau^2/2 = target; +inf if never.
  static Scalar time_to_reach(const Segment& s, Scalar target);
  const Segment& segment_at(Scalar t) const;
  void validate() const;

  std::string name_;
  std::vector<Segment> seg_;
  Scalar L_, horizon_;
  Scalar leave_;
};

// ---------------------------------------------------------------------------
// The thesis' figures (Tables 5.13 and 5.14), for printing beside measurements
// ---------------------------------------------------------------------------

/// One row of Table 5.13. movement_duration_s is NaN for "-" (scenario 3: the
/// load stops on the beam and never leaves).
struct BeamThesisHorizon {
  BeamScenario scenario;
  double max_speed_over_critical;  ///< maximal velocity / v_crit
  double movement_duration_s;
  double horizon_s;                ///< T_f as printed
};

std::array<BeamThesisHorizon, 4> beam_thesis_table_5_13();

/// One row of Table 5.14: J(T_f) normalised by the open-loop optimum.
struct BeamThesisResult {
  BeamScenario scenario;
  double passive;   ///< maximal constant control u0 = 1
  double adaptive;  ///< Lyapunov switching (Algorithm 3.5)
  double optimal;   ///< open-loop optimum (CasADi, multiple shooting) = 1
};

std::array<BeamThesisResult, 4> beam_thesis_table_5_14();

/// The "Avg." row of Table 5.14 as printed.
struct BeamThesisAverage {
  double passive, adaptive, optimal;
};
BeamThesisAverage beam_thesis_table_5_14_average();

}  // namespace plants
}  // namespace adastab

#include "adastab/plants/beam_moving_load_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace plants {
extern template std::vector<double> support_fractions<double>(SupportLayout);
extern template struct BeamParameters<double>;
extern template class BeamMovingLoad<double>;
extern template class LoadMotion<double>;
}  // namespace plants
}  // namespace adastab
