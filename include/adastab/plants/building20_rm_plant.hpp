// adastab/plants/building20_rm_plant.hpp -- the finite-element reference
// model (RM, structures/benchmark20_frame.hpp) with its hydraulic actuators
// as a simulation-engine plant (simulate/plant.hpp): the "real structure" of
// thesis Sec. 5.2 (Algorithm 5.2), stepped by an implicit scheme inside
// advance(). docs/plant_building20.md has the measured accuracy and speed.
//
// Model
// -----
//  Frame (n free DOFs, displacements d relative to the ground):
//      M d'' + C d' + K d = p_g x_g''(t) + B_a f_a(t),
//  p_g the ground-acceleration load, B_a (n x nf) the storey actuator
//  distribution (one actuator force per column line, Frame2d::
//  storey_force_matrix: B_a = 6 S' Z1' for the benchmark's six joints per
//  floor, the frame counterpart of 6 Z2 f_a), S (nf x n) the floor selector
//  (mean ux of a floor's joints). Actuators (5.36)/(5.40) on the frame's
//  drifts delta = Z1 S d:
//      f_a' = a1 (u - delta) - a2 delta' - a3 f_a.
//  Plant interface (the SM's layout, plants/building20.hpp):
//      state  x = [S d; S v; f_a / s]  (3 nf = 60; s = options.force_unit, MN by
//             default as the SM's; the frame's own d, v, a are internal),
//      input  u  (nf) stroke commands, held over the sample,
//      disturbance z = x_g'' (1), first-order held between z_begin and z_end,
//      output y = S a + x_g''  (nf): the absolute floor accelerations.
//
// Time stepping (each advance = `substeps` equal substeps of tau = h / substeps)
// ------------------------------------------------------------------------
//  Structure: Newmark average acceleration (trapezoidal rule; unconditionally
//  stable, second order, no numerical damping; structures/newmark.hpp has the
//  increment form used here). Actuators: the linear ODE integrated EXACTLY
//  over the substep for u held and the drift linear in time between
//  delta_n and delta_{n+1} (which is what the trapezoidal rule assumes of d:
//  the mean drift velocity is (delta_{n+1} - delta_n)/tau), so the stiff
//  actuator mode (a3 tau = 16 at tau = 10 ms) is neither unstable nor rings:
//      f_a(n+1) = E f_a(n) + a1 phi1 (u - delta_n) - gamma (delta_{n+1} - delta_n),
//      E = e^{-a3 tau}, phi1 = (1 - E)/a3, phi2 = tau/a3 - (1 - E)/a3^2,
//      gamma = (a1 phi2 + a2 phi1) / tau.
//  f_a(n+1) depends on the unknown d_{n+1}; substituted into the Newmark
//  equation at t_{n+1} it gives ONE monolithic linear system per substep,
//      (K + (2/tau) C + (4/tau^2) M + gamma B_a Z1 S) D = r_n,
//      r_n = M((4/tau) v_n + a_n) + C v_n - K d_n + p_g x_g''(t_{n+1})
//            + B_a (E f_a(n) + a1 phi1 (u - delta_n)),
//  whose matrix is symmetric positive definite (B_a Z1 S = 6 S' Z1' Z1 S is a
//  spring between adjacent floors) and is factorised ONCE by CHOLMOD per
//  substep length; a substep costs four sparse matrix-vector products and one
//  solve, and performs no heap allocation (structures/sparse_cholesky.hpp).
//  The coupling is exact within the scheme (no staggering lag, unlike the
//  thesis' ANSYS-MATLAB exchange of Algorithm 5.2, which integrated the
//  actuators after the structure over each sample). a_{n+1} satisfies the
//  equation of motion at t_{n+1}, so the output accelerations are consistent.
//  What the trapezoidal rule does NOT resolve is the fast actuator transient
//  inside a substep: the structure sees the force through its end values
//  (the impulse of a force that jumps at a sample instant is under-counted
//  by half a substep); substeps > 1 shrink this (docs: measured against the
//  exact ZOH of an equivalent shear building).
//  Cost integral (the engine's state_cost): int x'Q x over each substep by
//  the trapezoidal rule on the reduced state x (second order, the scheme's
//  own order; Q = cost_Q(), e.g. Eq. (5.49)).
//
// State resets (Plant::set_state)
// -------------------------------
//  The 60-vector does not determine the frame's 2553 DOFs. set_state(0) puts
//  the frame at rest (the thesis' (5.57)); a non-zero x is lifted by static
//  condensation: d = K^-1 S' (S K^-1 S')^-1 q (the frame deflected by floor
//  loads only, which reproduces S d = q exactly), v likewise from q', f_a
//  from x, a from the equation of motion with x_g'' = 0 (factorises K and M
//  once per lift: allowed at an event, not in the stepping loop).
//
// Preconditions (checked; names as below)
// ---------------------------------------
//  M, C, K sparse symmetric, the same size n >= 1, finite; S nf x n with
//  nf >= 1, B_a n x nf, p_g of size n, all finite; B_a Z1 S symmetric
//  (relative 1e-10: B_a proportional to S' Z1', which the benchmark's maps
//  are); actuator parameters valid; substeps >= 1; h > 0.
// @throws adastab::DimensionError / InvalidArgument a precondition above.
// @throws adastab::NumericalError the coupled effective stiffness (or K, M
//         when lifting a state) is not positive definite.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <memory>

#include "adastab/plants/building20.hpp"
#include "adastab/simulate/plant.hpp"
#include "adastab/structures/benchmark20_frame.hpp"
#include "adastab/structures/frame2d.hpp"

namespace adastab {
namespace plants {

/// The frame's matrices and maps (see the header comment).
struct ActuatedFrameModel {
  using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
  SparseMatrix M, C, K;        ///< n x n
  SparseMatrix floor_selector; ///< S: nf x n
  SparseMatrix actuator_matrix;///< B_a: n x nf (force of ONE actuator per column; includes the count)
  Eigen::VectorXd ground_load; ///< p_g (n)
};

struct ActuatedFramePlantOptions {
  int substeps = 4;          ///< Newmark substeps per advance (docs/plant_building20.md: accuracy)
  double force_unit = 1.0e6; ///< unit of the force states [N], as Building20Model::force_unit
};

class ActuatedFramePlant final : public simulate::Plant<double> {
  using Base = simulate::Plant<double>;

 public:
  using SparseMatrix = ActuatedFrameModel::SparseMatrix;
  using typename Base::ConstRef;
  using typename Base::Matrix;
  using typename Base::Vector;

  /// @throws DimensionError, InvalidArgument (see the header comment).
  ActuatedFramePlant(ActuatedFrameModel model, const HydraulicActuatorParameters& actuator,
                     const ActuatedFramePlantOptions& options = {});
  ~ActuatedFramePlant() override;

  const char* name() const noexcept override;
  bool is_linear() const noexcept override;  // false: advanced by Newmark, not exactly

  Eigen::Index dofs() const noexcept { return n_; }
  Eigen::Index floors() const noexcept { return nf_; }
  const ActuatedFrameModel& model() const noexcept { return m_; }
  const HydraulicActuatorParameters& actuator() const noexcept { return act_; }
  int substeps() const noexcept { return opt_.substeps; }
  /// Numeric factorisations so far (one per distinct substep length used).
  int factorisations() const noexcept { return factorisations_; }

  /// Frame state (relative to the ground).
  const Vector& displacement() const noexcept { return d_; }
  const Vector& velocity() const noexcept { return v_; }
  const Vector& acceleration() const noexcept { return a_; }
  /// S d: floor displacements relative to the ground [m].
  Vector floor_displacement() const;
  /// Z1 S d: inter-storey drifts [m].
  Vector drift() const;
  /// f_a: force of one actuator per storey [N].
  const Vector& actuator_force() const noexcept { return fa_; }
  /// max |f_a| over every substep end since construction / the last reset.
  double peak_actuator_force() const noexcept { return peak_fa_; }
  /// Absolute floor accelerations S a + x_g'' for a given ground acceleration.
  Vector floor_absolute_acceleration(double xg_ddot) const;

  void prepare(double h) override;

 protected:
  double do_advance(double t, double h, const ConstRef& u, const ConstRef& z0, const ConstRef& z1,
                    Eigen::Ref<Vector> x) override;
  void do_output(double t, const ConstRef& x, const ConstRef& u, const ConstRef& z,
                 Eigen::Ref<Vector> y) const override;
  void on_discontinuity() override;

 private:
  /// The CHOLMOD factorisation of the coupled effective stiffness (defined
  /// in the library: the SuiteSparse headers stay private).
  struct Factorisation;

  static Eigen::Index checked_floors(const ActuatedFrameModel& m);
  void set_tau(double tau);
  void lift(const Vector& x);

  ActuatedFrameModel m_;
  HydraulicActuatorParameters act_;
  ActuatedFramePlantOptions opt_;
  Eigen::Index n_ = 0, nf_ = 0;
  SparseMatrix Z1S_, G_;
  std::unique_ptr<Factorisation> chol_;
  double tau_ = 0.0, E_ = 0.0, phi1_ = 0.0, phi2_ = 0.0, gamma_ = 0.0;
  int factorisations_ = 0;
  double peak_fa_ = 0.0;
  Vector d_, v_, a_, rhs_, tmp_, D_, fa_, delta_, delta_new_, cfa_, xr_, x_end_, Qx_;
};

/// The RM's matrices and maps (Rayleigh damping with the given coefficients;
/// docs/interpretations.md#rayleigh-coefficients: RayleighCoefficients<double>::thesis() reproduces
/// the thesis). B_a is scaled to actuator.per_storey actuators per storey
/// (the frame's maps have one per column line, six).
/// @throws InvalidArgument (coefficients, an empty frame).
ActuatedFrameModel building20_rm_model(const structures::Benchmark20Frame& rm,
                                       const structures::RayleighCoefficients<double>& damping,
                                       const HydraulicActuatorParameters& actuator = {});

/// The RM as an engine plant (see the header comment).
ActuatedFramePlant make_building20_rm_plant(const structures::Benchmark20Frame& rm,
                                            const structures::RayleighCoefficients<double>& damping,
                                            const HydraulicActuatorParameters& actuator = {},
                                            const ActuatedFramePlantOptions& options = {});

/// The RM's k lowest natural frequencies [Hz] (structures::lowest_modes).
/// @throws as lowest_modes.
Eigen::VectorXd rm_natural_frequencies(const structures::Benchmark20Frame& rm, int k = 10);

/// The "actual masses of the levels of the RM model" (Remark 5.1) for the base
/// shear J4/J8: floor i's share of the horizontal rigid-body inertia,
///     m_i = sum over free ux DOFs e of h_i(y_e) (M_full r)_e,
/// with h_i the piecewise-linear hat function of the elevations (1 at floor
/// i, 0 at the floors above and below; the roof's is 1 above the floor
/// below). The hats form a partition of unity above the first floor, so the
/// m_i add up to the frame's horizontal mass above L1 minus the half storey
/// of columns below L2 that belongs to L1. @throws InvalidArgument.
Eigen::VectorXd rm_floor_masses(const structures::Benchmark20Frame& rm);

}  // namespace plants
}  // namespace adastab
