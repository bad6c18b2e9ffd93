// adastab/baseline/hinf.hpp -- H-infinity output-feedback regulator: the
// comparator of thesis Sec. 5.2, Eqs. (5.52)-(5.56), designed by the standard
// two-Riccati state-space solution and run sampled at h.
//
// Problem
// -------
//  Continuous generalised plant
//      x' = A x + B1 w + B2 u,
//      z  = C1 x + D11 w + D12 u,
//      y  = C2 x + D21 w + D22 u,
//  find a stabilising controller u = K y with ||T_zw||_inf < gamma (the L2 gain
//  of Eq. (5.52)), gamma close to the optimum gamma_opt.
//  Thesis setting (measured_disturbance_plant(), Eqs. (5.43), (5.52), (5.53),
//  (5.56)): w = the ground acceleration xe'' (Bz), z = [Q^{1/2} x; R^{1/2} u]
//  so that ||z||_2^2 = int x'Qx + u'Ru dt (Eq. (5.53)), and the controller reads
//  [y; xe''] -- the accelerometers y = C x (+ D_yu u) AND the measured ground
//  acceleration, an extra measurement channel: C2 = [C; 0], D21 = [0; I].
//
// Supported class (checked; anything else throws, see Preconditions)
// ------------------------------------------------------------------
//  * D11 = 0 (the thesis' Eq. (5.52) has no direct w -> z term). D11 != 0
//    needs the loop shifting of Safonov, Limebeer & Chiang (1989) and is not
//    implemented.
//  * D22 arbitrary: the controller K0 designed for D22 = 0 is strictly proper,
//    so K = K0 (I + D22 K0)^-1 has the realisation Ak = Ak0 - Bk0 D22 Ck0,
//    Bk = Bk0, Ck = Ck0, Dk = 0 (ZDG Sec. 17.2).
//  * D12, D21 need not be normalised: R12 = D12'D12 > 0 and R21 = D21 D21' > 0
//    and the cross terms D12'C1, B1 D21' enter the Riccati equations and gains
//    below directly (equivalent to the scalings u -> R12^{-1/2} u,
//    y -> R21^{-1/2} y and the standard removal of the cross terms).
//
// Formulas (Glover & Doyle 1988, Systems & Control Letters 11:167-172;
// Doyle, Glover, Khargonekar & Francis (DGKF) 1989, IEEE TAC 34(8):831-847;
// in the cross-term form of Zhou, Doyle & Glover (ZDG), "Robust and Optimal
// Control", 1996, Ch. 16-17). With g = gamma^-2:
//   X:  Ax'X + X Ax + X (g B1 B1' - B2 R12^-1 B2') X + C1'(I - D12 R12^-1 D12')C1 = 0,
//       Ax = A - B2 R12^-1 D12'C1;
//   Y:  Ay Y + Y Ay' + Y (g C1'C1 - C2' R21^-1 C2) Y + B1 (I - D21' R21^-1 D21) B1' = 0,
//       Ay = A - B1 D21' R21^-1 C2;
//   F = -R12^-1 (D12'C1 + B2'X),   L = -(B1 D21' + Y C2') R21^-1,
//   Z = (I - g Y X)^-1.
//  A stabilising controller with ||T_zw|| < gamma exists iff (DGKF Thm. 3)
//   (i) X = Ric(H_X) exists (Hamiltonian without imaginary-axis eigenvalues,
//       complementary stable subspace) and X >= 0, (ii) likewise Y >= 0,
//   (iii) rho(X Y) < gamma^2.
//  Central controller (u = F x^ with the worst-case-disturbance observer of
//  the output-estimation problem: r = w - g B1'X x, whose Riccati solution is
//  Z Y and gain Z L; the identity Z L = -(B1 D21' + Z Y (C2 + g D21 B1'X)')
//  R21^-1 holds because Z - I = g Z Y X):
//   Ak0 = A + g B1 B1'X + B2 F + Z L (C2 + g D21 B1'X),  Bk0 = -Z L,  Ck0 = F.
//  gamma -> infinity (g = 0) gives the H2/LQG central controller (Z = I).
//
// Riccati solver (the weights g B1B1' - B2R12^-1B2' are indefinite, so
// linalg::solve_care, which needs R > 0, does not apply): the stabilising
// solution of A'X + XA + XGX + Q = 0 from the stable invariant subspace of the
// Hamiltonian [[A, G], [-Q, -A']] (Laub 1979, IEEE TAC 24:913-921): complex
// Schur form (Eigen::ComplexSchur), stable eigenvalues moved to the top by
// unitary 2x2 swaps (the ztrexc reordering, Bai & Demmel 1993), X = U2 U1^-1.
// An eigenvalue with |Re| <= axis_tolerance * ||H||_F counts as imaginary (no
// solution at this gamma); U1 must be well conditioned (rcond > 100 n eps:
// complementarity); X must come out real and symmetric within sqrt(eps);
// then up to 3 Newton (Kleinman-type) refinement steps on the Lyapunov
// equation (A + GX)'D + D(A + GX) + Res(X) = 0 (linalg::solve_lyapunov), each
// kept only if it lowers the relative residual
//   ||Res||_F / (||Q||_F + 2 ||A'X||_F + ||XGX||_F)  <=  riccati_tolerance.
//  The state is balanced first (Osborne, powers of two, on [A, [B1 B2];
//  [C1; C2], 0] -- linalg::detail::balance_state): X, Y, F, L and the controller
//  are transformed back to the caller's coordinates. Closed-loop stability of
//  the resulting controller is verified at every accepted gamma.
//
// gamma search
// ------------
//  Upper bound: the H2 (g = 0) central controller stabilises, so
//  gamma_H2 = ||T_zw(K_H2)||_inf (linalg::hinf_norm, certified upper bound)
//  bounds gamma_opt from above; it is checked feasible (doubled up to
//  max_doublings times if roundoff says otherwise, capped by gamma_max).
//  Lower bound: halving until infeasible (D11 = 0, so 0 is the only a-priori
//  lower bound). Then geometric bisection, feasibility = (i)-(iii) plus a
//  stable closed loop, until hi / lo <= 1 + gamma_relative_tolerance.
//  gamma_opt := hi (the smallest gamma found feasible); the controller is the
//  central controller at gamma = gamma_factor * gamma_opt (default 1.05: near
//  gamma_opt, Z = (I - g Y X)^-1 and X, Y blow up and the central controller
//  acquires very fast poles; 5 % suboptimality keeps the realisation well
//  conditioned). The thesis does not state its gamma ("numerical procedure
//  suggested in [109, 110]"); its controller has Dk != 0 (Eq. (5.56)), ours,
//  the central one with D11 = 0, has Dk = 0 -- both are gamma-suboptimal.
//
// Noise-free measurements (the thesis' case)
// ------------------------------------------
//  Eqs. (5.43), (5.56) have no sensor noise: y = C x and the ground
//  acceleration is measured exactly, D21 = [0; 1] (rank 1 < 21 rows), which
//  violates the full-row-rank assumption on D21 (the filter Riccati equation
//  needs R21^-1, the problem is singular). Regularisation (default on,
//  regularize_measurements): every measurement receives an independent noise
//  channel of weight eps, w -> [w; v], B1 -> [B1, 0], D11 -> [D11, 0],
//  D21 -> [D21, eps I] (add_measurement_noise()). Default
//  eps = measurement_noise_relative * s21 with measurement_noise_relative =
//  1e-3 and s21 = ||D21||_2 (= 1 in the thesis setting), or, if D21 = 0,
//  s21 = ||C2||_2 ||B1||_2 / ||A||_2 (the high-frequency gain scale of
//  w -> y); options.measurement_noise > 0 sets eps directly (and is then
//  applied even when D21 already has full row rank). Effect: the design
//  bounds the gain from [w; v] to z, so gamma_opt(eps) >= the noise-free
//  infimum, is nondecreasing in eps and tends to it as eps -> 0; the norm from
//  the original w alone is <= gamma. The rows of y should be in comparable
//  units (a common eps for all rows); use add_measurement_noise() with a
//  vector for row-wise weights.
//
// Sampled operation (HinfController)
// ----------------------------------
//  At t_i the controller reads y_i = [in.measurement; in.disturbance] (the
//  order of Eq. (5.56)), outputs u_i = Ck xk_i + Dk y_i (held over
//  [t_i, t_i + h)), and advances its own state over [t_i, t_{i+1}] with the
//  measurement held: xk_{i+1} = e^{Ak h} xk_i + (int_0^h e^{Ak t} dt) Bk y_i,
//  the exact zero-order-hold solution (discretize::zoh, Van Loan). The thesis
//  integrated the controller state by RK4 with the measurements and the
//  control updated every h and checked that h = 0.01 s and h = 0.001 s give
//  the same results; the exact discretisation is what RK4 converges to when
//  its internal step is refined at fixed h (so the thesis' check is a check of
//  the sampling period, not of the integrator), and it stays exact and stable
//  for the fast poles of a near-optimal central controller (|lambda| h > 2.8
//  would make one RK4 step per sample unstable). As h -> 0 the sampled loop
//  converges to the continuous closed loop (O(h), tested).
//  The exponential is taken of the balanced controller realisation (Osborne,
//  powers of two, as in the design) and transformed back exactly: Eigen's
//  matrix exponential does not balance, and on a model in SI units (the
//  actuator gain a1 = 5.8e9 of Eq. (5.37) next to O(1) entries) the
//  unbalanced exponential loses the relative accuracy of the small entries
//  (measured on a 3-storey frame: entrywise errors of order 1 at
//  h = 1e-3 ... 1e-5 s, ~1e-8 at h = 1e-2 s).
//  update() does two matrix-vector products per output, no allocation.
//  Fallback (never NaN): a non-finite sample holds the last control and does
//  not advance xk (base class); a non-finite computed control (overflowed
//  state) gives u = 0 and resets xk = 0.
//
// Preconditions (checked by hinf_synthesis, in this order; names as below)
// -----------------------------------------------------------------------
//  Sizes (DimensionError naming "plant.X"): A n x n, n >= 1; B1 n x nw,
//  nw >= 1; B2 n x nu, nu >= 1; C1 nz x n; C2 ny x n, ny >= 1; D11 nz x nw;
//  D12 nz x nu; D21 ny x nw; D22 ny x nu. Finite entries (InvalidArgument).
//  Options (InvalidArgument naming the option): gamma >= 0 finite,
//  gamma_factor >= 1, gamma_relative_tolerance in (0, 1), gamma_max > 0,
//  max_bisection_steps >= 1, max_doublings >= 0, measurement_noise >= 0,
//  measurement_noise_relative > 0, riccati_tolerance, axis_tolerance,
//  rank_tolerance in (0, 1).
//  D11 = 0 (InvalidArgument "plant.D11": not supported).
//  D12 full column rank: sigma_min > rank_tolerance sigma_max
//  (NotWellPosedError "plant.D12"; the control must be penalised).
//  D21 full row rank after the optional regularisation (NotWellPosedError
//  "plant.D21", naming regularize_measurements).
//  (A, B2) stabilisable, (C2, A) detectable (linalg PBH tests, continuous;
//  NotWellPosedError "(A, B2)" / "(C2, A)").
//  rank [A - jwI, B2; C1, D12] = n + nu for all real w, i.e. (C1 (I - D12
//  R12^-1 D12'), Ax) has no unobservable mode on the imaginary axis
//  (NotWellPosedError "(A, B2, C1, D12)"), and rank [A - jwI, B1; C2, D21] =
//  n + ny, i.e. (Ay, B1 (I - D21' R21^-1 D21)) no uncontrollable mode there
//  (NotWellPosedError "(A, B1, C2, D21)").
//  Infeasible gamma: options.gamma given and infeasible, or no feasible gamma
//  <= options.gamma_max: NotWellPosedError ("options.gamma" /
//  "options.gamma_max"). No feasible gamma found within the doublings, or the
//  H2 controller fails: NumericalError.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>

#include "adastab/control/adaptive_controller.hpp"
#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/discretize/zoh.hpp"
#include "adastab/linalg/checks.hpp"
#include "adastab/linalg/hinf_norm.hpp"
#include "adastab/linalg/lyapunov.hpp"

namespace adastab {
namespace baseline {

/// The generalised plant (see the header comment).
template <typename Scalar>
struct GeneralizedPlant {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Matrix A, B1, B2, C1, D11, D12, C2, D21, D22;
  Eigen::Index states() const { return A.rows(); }
  Eigen::Index disturbances() const { return B1.cols(); }
  Eigen::Index controls() const { return B2.cols(); }
  Eigen::Index errors() const { return C1.rows(); }
  Eigen::Index measurements() const { return C2.rows(); }
};

template <typename Scalar>
struct HinfOptions {
  /// > 0: design at this gamma (no search); 0: search gamma_opt.
  Scalar gamma = 0;
  /// gamma used = gamma_factor * gamma_opt (>= 1; 1 uses the smallest feasible gamma found).
  Scalar gamma_factor = Scalar(1.05);
  /// Bisection stops when hi / lo <= 1 + this.
  Scalar gamma_relative_tolerance = Scalar(1e-4);
  /// Cap on the upper bound (inf: none).
  Scalar gamma_max = std::numeric_limits<Scalar>::infinity();
  int max_bisection_steps = 200;
  /// Doublings of the H2 bound allowed when roundoff declares it infeasible.
  int max_doublings = 60;
  /// Add eps-weighted sensor noise when D21 lacks full row rank (see header).
  bool regularize_measurements = true;
  /// > 0: eps of the sensor noise, always added. 0: automatic (see header).
  Scalar measurement_noise = 0;
  /// Automatic eps = this * s21 (header comment).
  Scalar measurement_noise_relative = Scalar(1e-3);
  /// Relative residual bound of the two Riccati solutions.
  Scalar riccati_tolerance = std::sqrt(std::numeric_limits<Scalar>::epsilon());
  /// A Hamiltonian eigenvalue with |Re| <= this * ||H||_F is on the imaginary axis.
  Scalar axis_tolerance = Scalar(1e-10);
  /// Relative rank / PBH / semidefiniteness tolerance.
  Scalar rank_tolerance = std::sqrt(std::numeric_limits<Scalar>::epsilon());
  /// Balance the state before solving (see header).
  bool balance = true;
};

/// Why a gamma was rejected (HinfDesign::last_rejection).
enum class HinfRejection {
  None,
  XImaginaryAxis,    ///< H_X has eigenvalues on the imaginary axis
  XNotComplementary, ///< stable subspace of H_X not a graph (U1 singular), or X not real/symmetric
  XResidual,         ///< X residual above riccati_tolerance
  XIndefinite,       ///< X not >= 0
  YImaginaryAxis,
  YNotComplementary,
  YResidual,
  YIndefinite,
  Coupling,          ///< rho(X Y) >= gamma^2
  ClosedLoopUnstable ///< the central controller does not stabilise (roundoff)
};

/// Human-readable reason (static storage).
const char* to_string(HinfRejection r) noexcept;

/// Result of hinf_synthesis(): the central controller
///   xk' = Ak xk + Bk y,  u = Ck xk + Dk y   (Dk = 0),
/// and the data of its design (caller's state coordinates).
template <typename Scalar>
struct HinfDesign {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Matrix Ak, Bk, Ck, Dk;
  /// gamma the controller was built for (gamma_factor * gamma_opt, or options.gamma).
  Scalar gamma = 0;
  /// Smallest feasible gamma found (NaN when options.gamma was given).
  Scalar gamma_opt = std::numeric_limits<Scalar>::quiet_NaN();
  /// Largest infeasible gamma found (gamma_opt in (gamma_lower, gamma_opt]).
  Scalar gamma_lower = 0;
  /// ||T_zw|| of the H2 central controller (the initial upper bound).
  Scalar gamma_h2 = std::numeric_limits<Scalar>::quiet_NaN();
  Matrix X, Y;           ///< Riccati solutions at gamma
  Matrix F, L;           ///< state-feedback gain (u = F x) and observer gain
  Scalar rho_xy = 0;     ///< rho(X Y) / gamma^2 (< 1)
  Scalar x_residual = 0, y_residual = 0;  ///< relative Riccati residuals
  Scalar closed_loop_abscissa = 0;        ///< max Re lambda of the closed loop (< 0)
  int feasibility_tests = 0;              ///< gammas tested
  HinfRejection last_rejection = HinfRejection::None;  ///< why the last infeasible gamma failed
  Scalar measurement_noise = 0;           ///< eps of the added sensor noise (0: none)
  GeneralizedPlant<Scalar> plant;         ///< the plant designed for (after regularisation)
};

/// The closed loop of a generalised plant with a controller (Ak, Bk, Ck, Dk):
/// state [x; xk], input w, output z. (I - Dk D22) must be invertible.
template <typename Scalar>
struct ClosedLoop {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Matrix A, B, C, D;
};

/// Thesis Sec. 5.2 generalised plant, Eqs. (5.43), (5.52), (5.53), (5.56):
/// w = the measured disturbance(s) (Bz), z = [Q^{1/2} x; R^{1/2} u] with
/// Q^{1/2} = Lambda_+^{1/2} V_+' (the nonzero eigenpairs of Q, so ||z||^2 =
/// x'Qx + u'Ru), R^{1/2} the transposed Cholesky factor; measurement
/// [y; w] with y = C x + Dyu u (Dyu empty: 0). The result has D21 = [0; I]
/// (noise-free), which hinf_synthesis regularises by default.
/// @throws DimensionError, InvalidArgument (non-finite, Q not symmetric PSD,
///         R not symmetric positive definite).
template <typename Scalar>
GeneralizedPlant<Scalar> measured_disturbance_plant(
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& A,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& B,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& Bz,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& C,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& Q,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& R,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& Dyu =
        Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>());

/// Adds an independent sensor-noise channel of weight eps_i to every
/// measurement i: w -> [w; v], B1 -> [B1, 0], D11 -> [D11, 0],
/// D21 -> [D21, diag(eps)]. @throws DimensionError (eps size), InvalidArgument
/// (eps not finite and > 0).
template <typename Scalar>
GeneralizedPlant<Scalar> add_measurement_noise(const GeneralizedPlant<Scalar>& plant,
                                               const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& eps);

/// add_measurement_noise() with the same eps for every measurement.
template <typename Scalar>
GeneralizedPlant<Scalar> add_measurement_noise(const GeneralizedPlant<Scalar>& plant, Scalar eps);

/// Closed loop of `plant` with (Ak, Bk, Ck, Dk): u = E (Ck xk + Dk C2 x + Dk D21 w),
/// E = (I - Dk D22)^-1. @throws DimensionError, NotWellPosedError (I - Dk D22 singular).
template <typename Scalar>
ClosedLoop<Scalar> closed_loop(const GeneralizedPlant<Scalar>& p,
                               const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& Ak,
                               const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& Bk,
                               const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& Ck,
                               const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& Dk);

/// Two-Riccati H-infinity synthesis with gamma search (see the header
/// comment for the formulas, the supported plant class, the regularisation
/// of noise-free measurements and everything that is thrown).
template <typename Scalar>
HinfDesign<Scalar> hinf_synthesis(const GeneralizedPlant<Scalar>& plant_in, const HinfOptions<Scalar>& o = {});

/// Sampled H-infinity output-feedback controller (Eq. (5.56)), exact ZOH of
/// the continuous controller with the held measurement (see the header
/// comment). Output feedback: state_size() = 0; it reads in.measurement (y)
/// and in.disturbance (the measured disturbance channels, appended to y in
/// that order).
template <typename Scalar>
class HinfController final : public AdaptiveController<Scalar> {
  using Base = AdaptiveController<Scalar>;

 public:
  using typename Base::Input;
  using typename Base::Matrix;
  using typename Base::Vector;

  /// Controller (Ak, Bk, Ck, Dk) on the input [y; z]: Bk and Dk have
  /// ny + n_measured_disturbances columns, the last n_measured_disturbances of
  /// which read in.disturbance.
  /// @throws DimensionError (sizes, n_measured_disturbances > columns),
  ///         InvalidArgument (non-finite, h not > 0).
  HinfController(const Matrix& Ak, const Matrix& Bk, const Matrix& Ck, const Matrix& Dk, Scalar h,
                 Eigen::Index n_measured_disturbances);

  /// From a design; the last n_measured_disturbances measurements of the
  /// design are read from in.disturbance.
  HinfController(const HinfDesign<Scalar>& design, Scalar h, Eigen::Index n_measured_disturbances);

  const char* name() const noexcept override;
  Scalar sampling_period() const noexcept { return h_; }
  /// Controller state xk(t_i) (at the next update: the state it will use).
  const Vector& controller_state() const noexcept { return xk_; }
  /// e^{Ak h} and int_0^h e^{Ak t} dt Bk.
  const Matrix& discrete_A() const noexcept { return Phi_; }
  const Matrix& discrete_B() const noexcept { return Gamma_; }

 protected:
  void compute_control(const Input& in, Eigen::Ref<Vector> u) override;
  void fallback_control(const Input&, Eigen::Ref<Vector> u) override;
  void do_reset() override;

 private:
  Scalar h_;
  Eigen::Index ny_ = 0;
  Matrix Phi_, Gamma_, Ck_, Dk_;
  Vector xk_, xk_next_, yin_;
};

}  // namespace baseline
}  // namespace adastab

#include "adastab/baseline/hinf_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace baseline {
extern template GeneralizedPlant<double> measured_disturbance_plant<double>(const Eigen::MatrixXd& A,
                                                                            const Eigen::MatrixXd& B,
                                                                            const Eigen::MatrixXd& Bz,
                                                                            const Eigen::MatrixXd& C,
                                                                            const Eigen::MatrixXd& Q,
                                                                            const Eigen::MatrixXd& R,
                                                                            const Eigen::MatrixXd& Dyu);
extern template GeneralizedPlant<double> add_measurement_noise<double>(const GeneralizedPlant<double>&,
                                                                       const Eigen::Matrix<double, Eigen::Dynamic, 1>&);
extern template GeneralizedPlant<double> add_measurement_noise<double>(const GeneralizedPlant<double>&, double);
extern template ClosedLoop<double> closed_loop<double>(const GeneralizedPlant<double>& p, const Eigen::MatrixXd& Ak,
                                                       const Eigen::MatrixXd& Bk, const Eigen::MatrixXd& Ck,
                                                       const Eigen::MatrixXd& Dk);
extern template HinfDesign<double> hinf_synthesis<double>(const GeneralizedPlant<double>&, const HinfOptions<double>&);
extern template class HinfController<double>;
}  // namespace baseline
}  // namespace adastab
