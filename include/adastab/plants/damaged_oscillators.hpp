// adastab/plants/damaged_oscillators.hpp -- two masses losing a spring's
// stiffness (thesis Sec. 5.4, Table 5.15, Eqs. (5.95)-(5.104)). Engine-
// independent: matrices, the damage event, the controllers' settings, an exact
// reference cost for a fixed linear feedback, and the thesis' reported figures.
//
// Model (Eqs. (5.95)-(5.99))
// --------------------------
// Masses m1, m2; spring k1 from the base to m1, k2 between the masses, k3 from
// m2 to the base; force u on m2. With q = [q1; q2] and x = [q; q'],
//     M q'' + K(k3) q = [0; 1] u,  M = diag(m1, m2),
//     K(k3) = [[k1 + k2, -k2], [-k2, k2 + k3]],
//     x' = A(k3) x + B u,  A(k3) = [[0, I], [-M^-1 K(k3), 0]],  B = [0; 0; 0; 1/m2].
// The damage: k3 on [0, Ts), k3' = k3_damaged on [Ts, T_end] (the text's
// words; Eq. (5.96)'s Heaviside form with H(0) = 1 would add both at t = Ts).
// At Ts the state is reset to x0 (docs/interpretations.md#state-reset-at-damage) so that both halves
// start alike.
//
// Cost (Eq. (5.100)): J = int (x'Qx + u'Ru) dt, Q = I, R = 1 (Eq. (5.102)),
// reported over [0, Ts] ("before") and [Ts, T_end] ("after").
//
// Controllers (Sec. 5.4 "Controllers setup")
// ------------------------------------------
// * Policy iteration (Algorithm 4.1): K0 = [0 0 0 -4] in the THESIS convention
//   u = K x (Eq. (5.104), a damper on m2). This library uses u = -K x: K0()
//   returns PolicyIteration::from_thesis_gain(K0_thesis()) = [0 0 0 4].
//   N = 10, dt = 0.165 s, h = N dt = 1.65 s, measurement times d_j = (j-1) dt
//   (docs/interpretations.md#measurement-times). The thesis' eps_start = 1, eps_stop = 1e-10 are
//   absolute on theta and eps_stop is unreachable (note 10); the library's
//   thresholds are relative ||P_i - P_ref||_F / ||P_ref||_F: eps_stop = 1e-3
//   (note 10), eps_start = 0.05, change test only while holding (note 9),
//   excitation guard at the library default (note 10).
// * LQR designed for k3 (before the damage) with the same Q, R (Eqs. (4.14)-(4.15)).
//
// Preconditions (OscillatorParameters::validate(), called by the constructor):
// m1, m2, k1, k2, k3 finite > 0; k3_damaged finite >= 0; 0 < Ts < T_end,
// finite; x0 of size 4, finite; Q 4x4 symmetric positive definite (policy
// iteration needs Q > 0); R finite > 0.
// @throws adastab::DimensionError  wrong sizes (x0, Q, K).
// @throws adastab::InvalidArgument everything else (names the field, e.g.
//                                  "OscillatorParameters::Ts").
#pragma once

#include <Eigen/Dense>

#include "adastab/control/policy_iteration.hpp"

namespace adastab {
namespace plants {

/// Table 5.15 and Eqs. (5.101)-(5.102).
template <typename Scalar = double>
struct OscillatorParameters {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  Scalar m1 = Scalar(1), m2 = Scalar(1);   ///< [kg]
  Scalar k1 = Scalar(1), k2 = Scalar(1);   ///< [N/m]
  Scalar k3 = Scalar(30);                  ///< before the damage [N/m]
  Scalar k3_damaged = Scalar(0.3);         ///< k3' after the damage [N/m]
  Scalar Ts = Scalar(30);                  ///< damage time [s]
  Scalar T_end = Scalar(60);               ///< simulation end [s]
  /// Reset the state to x0 at Ts (docs/interpretations.md#state-reset-at-damage; the thesis does).
  bool reset_state_at_damage = true;
  Vector x0 = (Vector(4) << Scalar(5e-2), Scalar(0), Scalar(0), Scalar(0)).finished();  ///< Eq. (5.101)
  Matrix Q = Matrix::Identity(4, 4);       ///< Eq. (5.102)
  Scalar R = Scalar(1);                    ///< Eq. (5.102)

  void validate() const;
};

/// The cost of Eq. (5.100) split at the damage time.
template <typename Scalar = double>
struct CostSplit {
  Scalar before;  ///< int_0^Ts
  Scalar after;   ///< int_Ts^T_end
};

/// The plant of Sec. 5.4 (see the header comment).
template <typename Scalar = double>
class DamagedOscillators {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  explicit DamagedOscillators(const OscillatorParameters<Scalar>& params = OscillatorParameters<Scalar>());

  const OscillatorParameters<Scalar>& parameters() const { return p_; }

  Matrix mass_matrix() const;
  /// K(k3) of Eq. (5.96).
  Matrix stiffness_matrix(Scalar k3) const;
  /// A(k3) of Eq. (5.99).
  Matrix A(Scalar k3) const;
  Matrix A_before() const { return A(p_.k3); }
  Matrix A_after() const { return A(p_.k3_damaged); }
  /// k3 in force at time t: k3 for t < Ts, k3' for t >= Ts.
  Scalar stiffness_at(Scalar t) const { return t < p_.Ts ? p_.k3 : p_.k3_damaged; }
  Matrix A_at(Scalar t) const { return A(stiffness_at(t)); }
  /// B of Eq. (5.99).
  Matrix B() const;
  Matrix Q() const { return p_.Q; }
  Matrix R() const;
  Vector x0() const { return p_.x0; }
  Scalar Ts() const { return p_.Ts; }
  Scalar T_end() const { return p_.T_end; }

  /// Eq. (5.104) as printed, thesis convention u = K x: [0 0 0 -4].
  static Matrix K0_thesis();
  /// The same law in the library convention u = -K x: [0 0 0 4].
  static Matrix K0();

  /// Policy-iteration settings of Sec. 5.4 (docs/interpretations.md,
  /// #measurement-times to #excitation-guard; see the header comment): dt = 0.165 s, N = 10 (h = 1.65 s), relative
  /// eps_stop = 1e-3, eps_start = 0.05, restart from K0.
  static PolicyIterationOptions<Scalar> policy_iteration_options();
  /// Adaptation period h = N dt of the options above (1.65 s).
  static Scalar adaptation_period() { return Scalar(10) * Scalar(0.165); }

  /// The CARE gain (library convention u = -K x) for stiffness k3, same Q, R.
  Matrix lqr_gain(Scalar k3) const;

  /// Exact J = int_0^duration (x'Qx + u'Ru) dt of the continuous closed loop
  /// x' = (A(k3) - B K) x, u = -K x, from x_init (Van Loan's integral by
  /// zoh_cost on sub-intervals of at most 0.1 s, so that an unstable loop
  /// does not lose accuracy in one large block exponential).
  Scalar feedback_cost(Scalar k3, const Matrix& K, Scalar duration, const Vector& x_init) const;
  /// The scenario's cost for one fixed gain K applied throughout (the LQR
  /// row): before = from x0 with k3 over [0, Ts]; after = from the reset state
  /// (x0, or the state at Ts if reset_state_at_damage is false) with k3' over
  /// [Ts, T_end].
  CostSplit<Scalar> fixed_gain_costs(const Matrix& K) const;

 private:
  static void check_k3(Scalar k3);
  OscillatorParameters<Scalar> p_;
};

/// Sec. 5.4 "Numerical results" as reported (Figs. 5.49-5.52 and the text).
struct OscillatorThesisResults {
  double J_after_lqr = 0.6679;            ///< cost over [Ts, T_end], LQR designed for k3 = 30
  double J_after_adaptive = 0.0555;       ///< cost over [Ts, T_end], policy iteration
  double improvement_percent = 91.690;    ///< 1 - J_adaptive / J_lqr, as printed
  double first_update_s = 1.65;           ///< first policy update (end of the first interval)
  double transition_end_s = 8.5;          ///< "from t = 1.65 s to t ~ 8.5 s" the law is updated each interval
  double settle_after_damage_s = 15.0;    ///< "to the equilibrium state in about 15 seconds" after Ts
  const char* detection = "almost immediately after Ts (Fig. 5.51)";
  const char* lqr_after_damage = "destabilises the plant: all variables diverge exponentially";
  const char* J_before = "not reported numerically; the LQR is best on [0, Ts) (Fig. 5.52)";
};

OscillatorThesisResults oscillator_thesis_results();

}  // namespace plants
}  // namespace adastab

#include "adastab/plants/damaged_oscillators_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace plants {
extern template struct OscillatorParameters<double>;
extern template class DamagedOscillators<double>;
}  // namespace plants
}  // namespace adastab
