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

inline const char* to_string(HinfRejection r) noexcept {
  switch (r) {
    case HinfRejection::None: return "feasible";
    case HinfRejection::XImaginaryAxis: return "X Hamiltonian has imaginary-axis eigenvalues";
    case HinfRejection::XNotComplementary: return "X Hamiltonian's stable subspace is not complementary";
    case HinfRejection::XResidual: return "X Riccati residual above tolerance";
    case HinfRejection::XIndefinite: return "X not positive semidefinite";
    case HinfRejection::YImaginaryAxis: return "Y Hamiltonian has imaginary-axis eigenvalues";
    case HinfRejection::YNotComplementary: return "Y Hamiltonian's stable subspace is not complementary";
    case HinfRejection::YResidual: return "Y Riccati residual above tolerance";
    case HinfRejection::YIndefinite: return "Y not positive semidefinite";
    case HinfRejection::Coupling: return "rho(X Y) >= gamma^2";
    case HinfRejection::ClosedLoopUnstable: return "central controller does not stabilise";
  }
  return "unknown";
}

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
        Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>()) {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  require_square("A", A);
  const Eigen::Index n = A.rows(), m = B.cols(), nd = Bz.cols(), ny = C.rows();
  require_size("B", B, n, m);
  require_size("Bz", Bz, n, nd);
  require_size("C", C, ny, n);
  require_size("Q", Q, n, n);
  require_size("R", R, m, m);
  if (Dyu.size() != 0) require_size("Dyu", Dyu, ny, m);
  require_finite("A", A);
  require_finite("B", B);
  require_finite("Bz", Bz);
  require_finite("C", C);
  require_finite("Q", Q);
  require_finite("R", R);
  require_finite("Dyu", Dyu);
  require_positive_semidefinite("Q", Q);
  require_positive_definite("R", R);
  const Matrix Qs = (Q + Q.transpose()) / Scalar(2);
  Eigen::SelfAdjointEigenSolver<Matrix> es(Qs);
  const Scalar lmax = es.eigenvalues().cwiseAbs().maxCoeff();
  Eigen::Index rank = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    if (es.eigenvalues()(i) > std::numeric_limits<Scalar>::epsilon() * Scalar(n) * lmax) ++rank;
  Matrix Qh(rank, n);
  for (Eigen::Index i = n - rank, k = 0; i < n; ++i, ++k)
    Qh.row(k) = std::sqrt(es.eigenvalues()(i)) * es.eigenvectors().col(i).transpose();
  const Matrix Rs = (R + R.transpose()) / Scalar(2);
  const Matrix Rh = Eigen::LLT<Matrix>(Rs).matrixU();  // Rh' Rh = R
  GeneralizedPlant<Scalar> p;
  p.A = A;
  p.B1 = Bz;
  p.B2 = B;
  p.C1 = Matrix::Zero(rank + m, n);
  p.C1.topRows(rank) = Qh;
  p.D11 = Matrix::Zero(rank + m, nd);
  p.D12 = Matrix::Zero(rank + m, m);
  p.D12.bottomRows(m) = Rh;
  p.C2 = Matrix::Zero(ny + nd, n);
  p.C2.topRows(ny) = C;
  p.D21 = Matrix::Zero(ny + nd, nd);
  p.D21.bottomRows(nd).setIdentity();
  p.D22 = Matrix::Zero(ny + nd, m);
  if (Dyu.size() != 0) p.D22.topRows(ny) = Dyu;
  return p;
}

/// Adds an independent sensor-noise channel of weight eps_i to every
/// measurement i: w -> [w; v], B1 -> [B1, 0], D11 -> [D11, 0],
/// D21 -> [D21, diag(eps)]. @throws DimensionError (eps size), InvalidArgument
/// (eps not finite and > 0).
template <typename Scalar>
GeneralizedPlant<Scalar> add_measurement_noise(const GeneralizedPlant<Scalar>& plant,
                                               const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& eps) {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::Index n = plant.A.rows(), nw = plant.B1.cols(), ny = plant.C2.rows(), nz = plant.C1.rows();
  require_size("eps", eps, ny, 1);
  for (Eigen::Index i = 0; i < ny; ++i) require_positive("eps", eps(i));
  require_size("plant.B1", plant.B1, n, nw);
  require_size("plant.D11", plant.D11, nz, nw);
  require_size("plant.D21", plant.D21, ny, nw);
  GeneralizedPlant<Scalar> p = plant;
  p.B1 = Matrix::Zero(n, nw + ny);
  p.B1.leftCols(nw) = plant.B1;
  p.D11 = Matrix::Zero(nz, nw + ny);
  p.D11.leftCols(nw) = plant.D11;
  p.D21 = Matrix::Zero(ny, nw + ny);
  p.D21.leftCols(nw) = plant.D21;
  p.D21.rightCols(ny) = eps.asDiagonal();
  return p;
}

/// add_measurement_noise() with the same eps for every measurement.
template <typename Scalar>
GeneralizedPlant<Scalar> add_measurement_noise(const GeneralizedPlant<Scalar>& plant, Scalar eps) {
  const Eigen::Matrix<Scalar, Eigen::Dynamic, 1> v = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>::Constant(plant.C2.rows(), eps);
  return add_measurement_noise(plant, v);
}

/// Closed loop of `plant` with (Ak, Bk, Ck, Dk): u = E (Ck xk + Dk C2 x + Dk D21 w),
/// E = (I - Dk D22)^-1. @throws DimensionError, NotWellPosedError (I - Dk D22 singular).
template <typename Scalar>
ClosedLoop<Scalar> closed_loop(const GeneralizedPlant<Scalar>& p,
                               const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& Ak,
                               const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& Bk,
                               const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& Ck,
                               const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& Dk) {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::Index n = p.A.rows(), nk = Ak.rows(), nu = p.B2.cols(), ny = p.C2.rows(), nw = p.B1.cols();
  require_size("Ak", Ak, nk, nk);
  require_size("Bk", Bk, nk, ny);
  require_size("Ck", Ck, nu, nk);
  require_size("Dk", Dk, nu, ny);
  Matrix IDD = Matrix::Identity(nu, nu) - Dk * p.D22;
  const Eigen::FullPivLU<Matrix> lu(IDD);
  if (!lu.isInvertible()) throw NotWellPosedError("Dk", "makes the loop ill-posed: I - Dk D22 is singular");
  const Matrix E = lu.inverse();
  // u = Ux x + Uk xk + Uw w
  const Matrix Ux = E * Dk * p.C2, Uk = E * Ck, Uw = E * Dk * p.D21;
  // y = C2 x + D21 w + D22 u
  const Matrix Yx = p.C2 + p.D22 * Ux, Yk = p.D22 * Uk, Yw = p.D21 + p.D22 * Uw;
  ClosedLoop<Scalar> c;
  c.A.resize(n + nk, n + nk);
  c.A.topLeftCorner(n, n) = p.A + p.B2 * Ux;
  c.A.topRightCorner(n, nk) = p.B2 * Uk;
  c.A.bottomLeftCorner(nk, n) = Bk * Yx;
  c.A.bottomRightCorner(nk, nk) = Ak + Bk * Yk;
  c.B.resize(n + nk, nw);
  c.B.topRows(n) = p.B1 + p.B2 * Uw;
  c.B.bottomRows(nk) = Bk * Yw;
  c.C.resize(p.C1.rows(), n + nk);
  c.C.leftCols(n) = p.C1 + p.D12 * Ux;
  c.C.rightCols(nk) = p.D12 * Uk;
  c.D = p.D11 + p.D12 * Uw;
  return c;
}

namespace detail {

template <typename Scalar>
using HMat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
template <typename Scalar>
using HVec = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

enum class RiccatiStatus { Ok, ImaginaryAxis, NotComplementary, Residual };

template <typename Scalar>
struct IndefiniteRiccati {
  RiccatiStatus status = RiccatiStatus::Ok;
  HMat<Scalar> X;
  Scalar residual = 0;
};

template <typename Scalar>
Scalar riccati_residual(const HMat<Scalar>& A, const HMat<Scalar>& G, const HMat<Scalar>& Q, const HMat<Scalar>& X,
                        HMat<Scalar>* res = nullptr) {
  const HMat<Scalar> AtX = A.transpose() * X;
  const HMat<Scalar> XGX = X * G * X;
  HMat<Scalar> R = AtX + AtX.transpose() + XGX + Q;
  R = (R + R.transpose()).eval() / Scalar(2);
  const Scalar scale = Q.norm() + Scalar(2) * AtX.norm() + XGX.norm();
  if (res) *res = R;
  return scale > Scalar(0) ? R.norm() / scale : R.norm();
}

/// Stabilising solution of A'X + XA + XGX + Q = 0 (G, Q symmetric, G
/// indefinite) from the ordered complex Schur form of [[A, G], [-Q, -A']].
template <typename Scalar>
IndefiniteRiccati<Scalar> solve_indefinite_care(const HMat<Scalar>& A, const HMat<Scalar>& G, const HMat<Scalar>& Q,
                                               const HinfOptions<Scalar>& o) {
  using Complex = std::complex<Scalar>;
  using CMat = Eigen::Matrix<Complex, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::Index n = A.rows(), N = 2 * n;
  IndefiniteRiccati<Scalar> r;
  // Symplectic scaling diag(I, t I): H_t = [[A, t G], [-Q / t, -A']] has the
  // eigenvalues of H and X = t X_t; t = sqrt(||Q|| / ||G||) (a power of two)
  // equalises the off-diagonal blocks, so that the axis test and the Schur
  // backward error are relative to ||A|| + sqrt(||G|| ||Q||), not to the
  // larger of ||G||, ||Q|| (a nearly noise-free measurement makes
  // C2' R21^-1 C2 huge while B1 (I - D21' R21^-1 D21) B1' is tiny).
  const Scalar gn = G.norm(), qn = Q.norm();
  const Scalar t = (gn > Scalar(0) && qn > Scalar(0)) ? linalg::detail::pow2_near(std::sqrt(qn / gn)) : Scalar(1);
  HMat<Scalar> H(N, N);
  H.topLeftCorner(n, n) = A;
  H.topRightCorner(n, n) = t * G;
  H.bottomLeftCorner(n, n) = -Q / t;
  H.bottomRightCorner(n, n) = -A.transpose();
  Eigen::ComplexSchur<CMat> cs(H.template cast<Complex>());
  if (cs.info() != Eigen::Success) {
    r.status = RiccatiStatus::ImaginaryAxis;
    return r;
  }
  CMat T = cs.matrixT();
  CMat U = cs.matrixU();
  const Scalar tau = o.axis_tolerance * H.norm();
  Eigen::Index stable = 0;
  for (Eigen::Index i = 0; i < N; ++i) {
    const Scalar re = T(i, i).real();
    if (std::abs(re) <= tau) {
      r.status = RiccatiStatus::ImaginaryAxis;
      return r;
    }
    if (re < 0) ++stable;
  }
  if (stable != n) {
    r.status = RiccatiStatus::ImaginaryAxis;
    return r;
  }
  // Reorder: bubble each stable eigenvalue up to the next free top position
  // by unitary 2x2 swaps (ztrexc).
  Eigen::Index top = 0;
  for (Eigen::Index i = 0; i < N; ++i) {
    if (!(T(i, i).real() < 0)) continue;
    for (Eigen::Index j = i; j > top; --j) {
      const Eigen::Index k = j - 1;  // swap diagonal positions k and k + 1
      const Complex a = T(k, k), b = T(k, k + 1), c = T(k + 1, k + 1);
      Complex v0 = b, v1 = c - a;
      const Scalar nv = std::sqrt(std::norm(v0) + std::norm(v1));
      if (!(nv > Scalar(0))) continue;
      v0 /= nv;
      v1 /= nv;
      Eigen::Matrix<Complex, 2, 2> Gr;
      Gr << v0, -std::conj(v1), v1, std::conj(v0);
      T.block(k, k, 2, N - k) = (Gr.adjoint() * T.block(k, k, 2, N - k)).eval();
      T.block(0, k, k + 2, 2) = (T.block(0, k, k + 2, 2) * Gr).eval();
      T(k + 1, k) = Complex(0);
      U.middleCols(k, 2) = (U.middleCols(k, 2) * Gr).eval();
    }
    ++top;
  }
  const CMat U1 = U.topLeftCorner(n, n), U2 = U.bottomLeftCorner(n, n);
  const Eigen::PartialPivLU<CMat> lu(U1.transpose());
  if (!(lu.rcond() > Scalar(100) * Scalar(n) * std::numeric_limits<Scalar>::epsilon())) {
    r.status = RiccatiStatus::NotComplementary;
    return r;
  }
  const CMat Xc = lu.solve(U2.transpose()).transpose();
  const Scalar xn = Xc.norm();
  const Scalar loose = std::sqrt(std::numeric_limits<Scalar>::epsilon()) / lu.rcond();
  if (!Xc.allFinite() || Xc.imag().norm() > std::max(loose, Scalar(1e-6)) * std::max(xn, Scalar(1)) ||
      (Xc - Xc.transpose()).norm() > std::max(loose, Scalar(1e-6)) * std::max(xn, Scalar(1))) {
    r.status = RiccatiStatus::NotComplementary;
    return r;
  }
  HMat<Scalar> X = t * Xc.real();
  X = (X + X.transpose()).eval() / Scalar(2);
  HMat<Scalar> res;
  Scalar rel = riccati_residual(A, G, Q, X, &res);
  for (int step = 0; step < 3 && rel > Scalar(10) * std::numeric_limits<Scalar>::epsilon(); ++step) {
    try {
      const HMat<Scalar> Acl = A + G * X;
      const HMat<Scalar> D = linalg::solve_lyapunov(Acl, res);
      HMat<Scalar> Xn = X + D;
      HMat<Scalar> resn;
      const Scalar reln = riccati_residual(A, G, Q, Xn, &resn);
      if (!(reln < rel)) break;
      X = Xn;
      res = resn;
      rel = reln;
    } catch (const std::exception&) {
      break;
    }
  }
  r.X = X;
  r.residual = rel;
  if (!(rel <= o.riccati_tolerance)) r.status = RiccatiStatus::Residual;
  return r;
}

template <typename Scalar>
bool is_psd(const HMat<Scalar>& X, Scalar tol) {
  Eigen::SelfAdjointEigenSolver<HMat<Scalar>> es(X, Eigen::EigenvaluesOnly);
  const Scalar lmax = es.eigenvalues().cwiseAbs().maxCoeff();
  return es.eigenvalues().minCoeff() >= -tol * std::max(lmax, std::numeric_limits<Scalar>::min());
}

/// Gamma-independent data of the (balanced) plant.
template <typename Scalar>
struct HinfData {
  GeneralizedPlant<Scalar> p;  // balanced
  HVec<Scalar> d;              // x = diag(d) x_b
  HMat<Scalar> R12i, R21i;     // inverses (SPD, via Cholesky)
  HMat<Scalar> Ax, Qx, Gx2, B1B1t;
  HMat<Scalar> AyT, Qy, Gy2, C1tC1;
};

template <typename Scalar>
struct HinfAttempt {
  HinfRejection rejection = HinfRejection::None;
  HMat<Scalar> X, Y, F, L, Ak, Bk, Ck;
  Scalar x_res = 0, y_res = 0, rho = 0, abscissa = 0;
};

/// Feasibility test and central controller at g = gamma^-2 (g = 0: H2).
template <typename Scalar>
HinfAttempt<Scalar> hinf_attempt(const HinfData<Scalar>& d, Scalar g, const HinfOptions<Scalar>& o) {
  HinfAttempt<Scalar> a;
  const auto& p = d.p;
  const Eigen::Index n = p.A.rows();
  const HMat<Scalar> Gx = g * d.B1B1t - d.Gx2;
  IndefiniteRiccati<Scalar> rx = solve_indefinite_care<Scalar>(d.Ax, Gx, d.Qx, o);
  a.x_res = rx.residual;
  if (rx.status == RiccatiStatus::ImaginaryAxis) { a.rejection = HinfRejection::XImaginaryAxis; return a; }
  if (rx.status == RiccatiStatus::NotComplementary) { a.rejection = HinfRejection::XNotComplementary; return a; }
  if (rx.status == RiccatiStatus::Residual) { a.rejection = HinfRejection::XResidual; return a; }
  if (!is_psd<Scalar>(rx.X, o.rank_tolerance)) { a.rejection = HinfRejection::XIndefinite; return a; }
  const HMat<Scalar> Gy = g * d.C1tC1 - d.Gy2;
  IndefiniteRiccati<Scalar> ry = solve_indefinite_care<Scalar>(d.AyT, Gy, d.Qy, o);
  a.y_res = ry.residual;
  if (ry.status == RiccatiStatus::ImaginaryAxis) { a.rejection = HinfRejection::YImaginaryAxis; return a; }
  if (ry.status == RiccatiStatus::NotComplementary) { a.rejection = HinfRejection::YNotComplementary; return a; }
  if (ry.status == RiccatiStatus::Residual) { a.rejection = HinfRejection::YResidual; return a; }
  if (!is_psd<Scalar>(ry.X, o.rank_tolerance)) { a.rejection = HinfRejection::YIndefinite; return a; }
  a.X = rx.X;
  a.Y = ry.X;
  // (iii) rho(X Y) < gamma^2, i.e. rho(g X Y) < 1.
  const HMat<Scalar> XY = a.X * a.Y;
  Eigen::EigenSolver<HMat<Scalar>> exy(XY, false);
  a.rho = g * exy.eigenvalues().cwiseAbs().maxCoeff();
  if (!(a.rho < Scalar(1))) { a.rejection = HinfRejection::Coupling; return a; }
  HMat<Scalar> Zinv = HMat<Scalar>::Identity(n, n) - g * a.Y * a.X;
  const Eigen::PartialPivLU<HMat<Scalar>> zlu(Zinv);
  if (!(zlu.rcond() > Scalar(100) * Scalar(n) * std::numeric_limits<Scalar>::epsilon())) {
    a.rejection = HinfRejection::Coupling;
    return a;
  }
  a.F = -d.R12i * (p.D12.transpose() * p.C1 + p.B2.transpose() * a.X);
  a.L = -(p.B1 * p.D21.transpose() + a.Y * p.C2.transpose()) * d.R21i;
  const HMat<Scalar> ZL = zlu.solve(a.L);
  const HMat<Scalar> C2t = p.C2 + g * p.D21 * p.B1.transpose() * a.X;
  const HMat<Scalar> Ahat = p.A + g * d.B1B1t * a.X + p.B2 * a.F + ZL * C2t;
  a.Bk = -ZL;
  a.Ck = a.F;
  a.Ak = Ahat - a.Bk * p.D22 * a.Ck;
  // Closed loop [x; xk]: x' = A x + B2 F xk, xk' = Bk C2 x + Ahat xk.
  HMat<Scalar> Acl(2 * n, 2 * n);
  Acl.topLeftCorner(n, n) = p.A;
  Acl.topRightCorner(n, n) = p.B2 * a.F;
  Acl.bottomLeftCorner(n, n) = a.Bk * p.C2;
  Acl.bottomRightCorner(n, n) = Ahat;
  Eigen::EigenSolver<HMat<Scalar>> ecl(Acl, false);
  a.abscissa = ecl.info() == Eigen::Success ? ecl.eigenvalues().real().maxCoeff()
                                            : std::numeric_limits<Scalar>::infinity();
  if (!(a.abscissa < -Scalar(100) * std::numeric_limits<Scalar>::epsilon() * Acl.norm())) {
    a.rejection = HinfRejection::ClosedLoopUnstable;
    return a;
  }
  return a;
}

template <typename Scalar>
Scalar sigma_min_ratio(const HMat<Scalar>& M) {
  if (M.size() == 0) return Scalar(0);
  Eigen::JacobiSVD<HMat<Scalar>> svd(M);
  const auto& s = svd.singularValues();
  const Scalar smax = s(0);
  return smax > Scalar(0) ? s(s.size() - 1) / smax : Scalar(0);
}

/// True iff (C, A) has an unobservable eigenvalue on the imaginary axis
/// (within tol); `where` receives its frequency.
template <typename Scalar>
bool unobservable_on_axis(const HMat<Scalar>& A, const HMat<Scalar>& C, Scalar tol, Scalar& where) {
  using Complex = std::complex<Scalar>;
  using CMat = Eigen::Matrix<Complex, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::Index n = A.rows();
  const Scalar an = A.norm();
  const Scalar cn = C.norm();
  const Scalar sc = (cn > Scalar(0) && an > Scalar(0)) ? an / cn : Scalar(1);
  Eigen::EigenSolver<HMat<Scalar>> es(A, false);
  if (es.info() != Eigen::Success) throw NumericalError("hinf_synthesis: eigenvalues did not converge");
  const Scalar margin = tol * std::max(Scalar(1), an);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Complex l = es.eigenvalues()(i);
    if (std::abs(l.real()) > margin || l.imag() < Scalar(0)) continue;
    CMat M(n + C.rows(), n);
    M.topRows(n) = A.template cast<Complex>();
    M.topRows(n).diagonal().array() -= Complex(0, l.imag());
    M.bottomRows(C.rows()) = (sc * C).template cast<Complex>();
    Eigen::JacobiSVD<CMat> svd(M);
    const Scalar smin = svd.singularValues()(n - 1);
    const Scalar s = std::max(an, (sc * C).norm());
    if (smin <= tol * std::max(s, std::numeric_limits<Scalar>::min())) {
      where = l.imag();
      return true;
    }
  }
  return false;
}

template <typename Scalar>
void check_plant(const GeneralizedPlant<Scalar>& p) {
  require_square("plant.A", p.A);
  const Eigen::Index n = p.A.rows(), nw = p.B1.cols(), nu = p.B2.cols(), nz = p.C1.rows(), ny = p.C2.rows();
  require_size("plant.B1", p.B1, n, nw);
  require_size("plant.B2", p.B2, n, nu);
  if (nw == 0) throw DimensionError("plant.B1", "must have at least one column (disturbance)");
  if (nu == 0) throw DimensionError("plant.B2", "must have at least one column (control)");
  require_size("plant.C1", p.C1, nz, n);
  require_size("plant.C2", p.C2, ny, n);
  if (ny == 0) throw DimensionError("plant.C2", "must have at least one row (measurement)");
  require_size("plant.D11", p.D11, nz, nw);
  require_size("plant.D12", p.D12, nz, nu);
  require_size("plant.D21", p.D21, ny, nw);
  require_size("plant.D22", p.D22, ny, nu);
  require_finite("plant.A", p.A);
  require_finite("plant.B1", p.B1);
  require_finite("plant.B2", p.B2);
  require_finite("plant.C1", p.C1);
  require_finite("plant.C2", p.C2);
  require_finite("plant.D11", p.D11);
  require_finite("plant.D12", p.D12);
  require_finite("plant.D21", p.D21);
  require_finite("plant.D22", p.D22);
}

template <typename Scalar>
void check_options(const HinfOptions<Scalar>& o) {
  const auto finite = [](Scalar v) { return std::isfinite(static_cast<double>(v)); };
  const auto in01 = [&](Scalar v) { return finite(v) && v > Scalar(0) && v < Scalar(1); };
  if (!(finite(o.gamma) && o.gamma >= Scalar(0))) throw InvalidArgument("options.gamma", "must be finite and >= 0");
  if (!(finite(o.gamma_factor) && o.gamma_factor >= Scalar(1)))
    throw InvalidArgument("options.gamma_factor", "must be finite and >= 1");
  if (!in01(o.gamma_relative_tolerance)) throw InvalidArgument("options.gamma_relative_tolerance", "must be in (0, 1)");
  if (!(o.gamma_max > Scalar(0))) throw InvalidArgument("options.gamma_max", "must be > 0");
  if (o.max_bisection_steps < 1) throw InvalidArgument("options.max_bisection_steps", "must be >= 1");
  if (o.max_doublings < 0) throw InvalidArgument("options.max_doublings", "must be >= 0");
  if (!(finite(o.measurement_noise) && o.measurement_noise >= Scalar(0)))
    throw InvalidArgument("options.measurement_noise", "must be finite and >= 0");
  if (!(finite(o.measurement_noise_relative) && o.measurement_noise_relative > Scalar(0)))
    throw InvalidArgument("options.measurement_noise_relative", "must be finite and > 0");
  if (!in01(o.riccati_tolerance)) throw InvalidArgument("options.riccati_tolerance", "must be in (0, 1)");
  if (!in01(o.axis_tolerance)) throw InvalidArgument("options.axis_tolerance", "must be in (0, 1)");
  if (!in01(o.rank_tolerance)) throw InvalidArgument("options.rank_tolerance", "must be in (0, 1)");
}

template <typename Scalar>
Scalar norm2(const HMat<Scalar>& M) {
  if (M.size() == 0) return Scalar(0);
  return Eigen::JacobiSVD<HMat<Scalar>>(M).singularValues()(0);
}

template <typename Scalar>
HMat<Scalar> spd_inverse(const HMat<Scalar>& M) {
  const HMat<Scalar> S = (M + M.transpose()) / Scalar(2);
  Eigen::LLT<HMat<Scalar>> llt(S);
  return llt.solve(HMat<Scalar>::Identity(S.rows(), S.cols()));
}

}  // namespace detail

/// Two-Riccati H-infinity synthesis with gamma search (see the header
/// comment for the formulas, the supported plant class, the regularisation
/// of noise-free measurements and everything that is thrown).
template <typename Scalar>
HinfDesign<Scalar> hinf_synthesis(const GeneralizedPlant<Scalar>& plant_in, const HinfOptions<Scalar>& o = {}) {
  using Matrix = detail::HMat<Scalar>;
  using Vector = detail::HVec<Scalar>;
  detail::check_plant(plant_in);
  detail::check_options(o);
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  {
    const Scalar scale = plant_in.D12.norm() + plant_in.D21.norm() + plant_in.C1.norm() + plant_in.B1.norm();
    if (plant_in.D11.norm() > Scalar(100) * eps * scale)
      throw InvalidArgument("plant.D11", "must be zero (D11 != 0 needs loop shifting, not implemented)");
  }
  if (plant_in.C1.rows() < plant_in.B2.cols() ||
      !(detail::sigma_min_ratio<Scalar>(plant_in.D12) > o.rank_tolerance))
    throw NotWellPosedError("plant.D12",
                            "must have full column rank (every control must be penalised in z, R > 0)");

  // Measurement-noise regularisation.
  GeneralizedPlant<Scalar> plant = plant_in;
  Scalar noise = 0;
  const bool d21_full = plant_in.D21.rows() <= plant_in.D21.cols() &&
                        detail::sigma_min_ratio<Scalar>(Matrix(plant_in.D21.transpose())) > o.rank_tolerance;
  if (o.measurement_noise > Scalar(0)) {
    noise = o.measurement_noise;
  } else if (!d21_full && o.regularize_measurements) {
    Scalar s21 = detail::norm2<Scalar>(plant_in.D21);
    if (!(s21 > Scalar(0))) {
      const Scalar an = detail::norm2<Scalar>(plant_in.A);
      s21 = detail::norm2<Scalar>(plant_in.C2) * detail::norm2<Scalar>(plant_in.B1) / (an > Scalar(0) ? an : Scalar(1));
    }
    if (!(s21 > Scalar(0)))
      throw NotWellPosedError("plant.D21", "is rank deficient and cannot be regularised: B1 or C2 is zero");
    noise = o.measurement_noise_relative * s21;
  } else if (!d21_full) {
    throw NotWellPosedError("plant.D21",
                            "must have full row rank (a noise-free measurement makes the problem singular; "
                            "set options.regularize_measurements or options.measurement_noise)");
  }
  if (noise > Scalar(0)) plant = add_measurement_noise(plant_in, noise);
  const Eigen::Index n = plant.A.rows();

  // Balance the state.
  detail::HinfData<Scalar> d;
  d.d = Vector::Ones(n);
  if (o.balance) {
    Matrix B(n, plant.B1.cols() + plant.B2.cols());
    B << plant.B1, plant.B2;
    Matrix C(plant.C1.rows() + plant.C2.rows(), n);
    C << plant.C1, plant.C2;
    d.d = linalg::detail::balance_state<Scalar>(plant.A, B, C);
  }
  const Vector di = d.d.cwiseInverse();
  d.p = plant;
  d.p.A = di.asDiagonal() * plant.A * d.d.asDiagonal();
  d.p.B1 = di.asDiagonal() * plant.B1;
  d.p.B2 = di.asDiagonal() * plant.B2;
  d.p.C1 = plant.C1 * d.d.asDiagonal();
  d.p.C2 = plant.C2 * d.d.asDiagonal();
  const auto& p = d.p;
  d.R12i = detail::spd_inverse<Scalar>(Matrix(p.D12.transpose() * p.D12));
  d.R21i = detail::spd_inverse<Scalar>(Matrix(p.D21 * p.D21.transpose()));
  d.Ax = p.A - p.B2 * d.R12i * p.D12.transpose() * p.C1;
  const Matrix C1perp = p.C1 - p.D12 * d.R12i * p.D12.transpose() * p.C1;  // (I - D12 R12^-1 D12') C1
  d.Qx = C1perp.transpose() * C1perp;                                        // projector: P'P = P
  d.Qx = (d.Qx + d.Qx.transpose()).eval() / Scalar(2);
  d.Gx2 = p.B2 * d.R12i * p.B2.transpose();
  d.B1B1t = p.B1 * p.B1.transpose();
  const Matrix Ay = p.A - p.B1 * p.D21.transpose() * d.R21i * p.C2;
  d.AyT = Ay.transpose();
  const Matrix B1perp = p.B1 - p.B1 * p.D21.transpose() * d.R21i * p.D21;  // B1 (I - D21' R21^-1 D21)
  d.Qy = B1perp * B1perp.transpose();
  d.Gy2 = p.C2.transpose() * d.R21i * p.C2;
  d.C1tC1 = p.C1.transpose() * p.C1;

  // Assumptions.
  if (!linalg::is_stabilizable(p.A, p.B2, linalg::TimeDomain::Continuous, o.rank_tolerance))
    throw NotWellPosedError("(A, B2)", "must be stabilisable (continuous PBH test)");
  if (!linalg::is_detectable(p.A, p.C2, linalg::TimeDomain::Continuous, o.rank_tolerance))
    throw NotWellPosedError("(C2, A)", "must be detectable (continuous PBH test)");
  {
    Scalar w = 0;
    if (detail::unobservable_on_axis<Scalar>(d.Ax, C1perp, o.rank_tolerance, w)) {
      std::ostringstream msg;
      msg << "violate rank [A - jwI, B2; C1, D12] = n + nu at w = " << w
          << " (an imaginary-axis zero of the control-to-error channel)";
      throw NotWellPosedError("(A, B2, C1, D12)", msg.str());
    }
    if (detail::unobservable_on_axis<Scalar>(Ay.transpose().eval(), B1perp.transpose().eval(), o.rank_tolerance, w)) {
      std::ostringstream msg;
      msg << "violate rank [A - jwI, B1; C2, D21] = n + ny at w = " << w
          << " (an imaginary-axis zero of the disturbance-to-measurement channel)";
      throw NotWellPosedError("(A, B1, C2, D21)", msg.str());
    }
  }

  HinfDesign<Scalar> out;
  out.measurement_noise = noise;
  out.plant = plant;
  detail::HinfAttempt<Scalar> best;
  const auto attempt = [&](Scalar gamma) {
    ++out.feasibility_tests;
    detail::HinfAttempt<Scalar> a = detail::hinf_attempt<Scalar>(d, Scalar(1) / (gamma * gamma), o);
    if (a.rejection != HinfRejection::None) out.last_rejection = a.rejection;
    return a;
  };

  Scalar gamma_used = 0;
  if (o.gamma > Scalar(0)) {
    best = attempt(o.gamma);
    if (best.rejection != HinfRejection::None)
      throw NotWellPosedError("options.gamma", std::string("is infeasible: ") + to_string(best.rejection));
    gamma_used = o.gamma;
  } else {
    // Upper bound from the H2 central controller.
    detail::HinfAttempt<Scalar> h2 = detail::hinf_attempt<Scalar>(d, Scalar(0), o);
    ++out.feasibility_tests;
    if (h2.rejection != HinfRejection::None)
      throw NumericalError(std::string("hinf_synthesis: the H2 central controller failed: ") + to_string(h2.rejection));
    const ClosedLoop<Scalar> cl =
        closed_loop<Scalar>(p, h2.Ak, h2.Bk, h2.Ck, Matrix::Zero(p.B2.cols(), p.C2.rows()));
    linalg::HinfNormOptions<Scalar> no;
    no.relative_tolerance = std::min(Scalar(1e-6), o.gamma_relative_tolerance / Scalar(10));
    const linalg::HinfNormResult<Scalar> nr = linalg::hinf_norm(cl.A, cl.B, cl.C, cl.D, no);
    out.gamma_h2 = nr.norm;
    if (!(nr.norm > Scalar(0))) {
      // T_zw = 0 for the H2 controller: gamma_opt = 0, nothing to trade off.
      best = h2;
      out.gamma_opt = 0;
      gamma_used = 0;
    } else {
      Scalar hi = std::isfinite(static_cast<double>(nr.upper_bound)) ? nr.upper_bound : nr.norm;
      hi *= Scalar(1) + o.gamma_relative_tolerance;
      if (hi > o.gamma_max) hi = o.gamma_max;
      detail::HinfAttempt<Scalar> ahi = attempt(hi);
      int doublings = 0;
      while (ahi.rejection != HinfRejection::None) {
        if (hi >= o.gamma_max) {
          std::ostringstream msg;
          msg << "admits no feasible gamma <= " << o.gamma_max << " (last rejection: " << to_string(ahi.rejection)
              << "; the H2 controller achieves " << nr.norm << ")";
          throw NotWellPosedError("options.gamma_max", msg.str());
        }
        if (doublings++ >= o.max_doublings)
          throw NumericalError(std::string("hinf_synthesis: no feasible gamma found up to ") + std::to_string(double(hi)) +
                               " (" + to_string(ahi.rejection) + ")");
        hi = std::min(Scalar(2) * hi, o.gamma_max);
        ahi = attempt(hi);
      }
      Scalar lo = 0;
      for (int k = 0; k < o.max_bisection_steps; ++k) {
        const Scalar mid = lo > Scalar(0) ? std::sqrt(lo * hi) : hi / Scalar(2);
        if (lo > Scalar(0) && hi <= lo * (Scalar(1) + o.gamma_relative_tolerance)) break;
        if (!(mid > Scalar(0)) || !(mid < hi)) break;
        detail::HinfAttempt<Scalar> am = attempt(mid);
        if (am.rejection == HinfRejection::None) {
          hi = mid;
          ahi = am;
        } else {
          lo = mid;
        }
      }
      out.gamma_opt = hi;
      out.gamma_lower = lo;
      best = ahi;
      gamma_used = hi;
      if (o.gamma_factor > Scalar(1)) {
        const Scalar g = o.gamma_factor * hi;
        detail::HinfAttempt<Scalar> af = attempt(g);
        if (af.rejection == HinfRejection::None) {
          best = af;
          gamma_used = g;
        }
      }
    }
  }

  // Back to the caller's coordinates: x = D x_b.
  const auto& D = d.d;
  out.gamma = gamma_used;
  out.X = di.asDiagonal() * best.X * di.asDiagonal();
  out.Y = D.asDiagonal() * best.Y * D.asDiagonal();
  out.F = best.F * di.asDiagonal();
  out.L = D.asDiagonal() * best.L;
  out.Ak = D.asDiagonal() * best.Ak * di.asDiagonal();
  out.Bk = D.asDiagonal() * best.Bk;
  out.Ck = best.Ck * di.asDiagonal();
  out.Dk = Matrix::Zero(plant.B2.cols(), plant.C2.rows());
  out.rho_xy = best.rho;
  out.x_residual = best.x_res;
  out.y_residual = best.y_res;
  out.closed_loop_abscissa = best.abscissa;
  return out;
}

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
                 Eigen::Index n_measured_disturbances)
      : Base(0, Ck.rows(), n_measured_disturbances, 0), h_(h) {
    require_positive("h", h);
    require_square("Ak", Ak, true);
    const Eigen::Index nk = Ak.rows(), nin = Bk.cols(), m = Ck.rows();
    require_size("Bk", Bk, nk, nin);
    require_size("Ck", Ck, m, nk);
    require_size("Dk", Dk, m, nin);
    if (m == 0) throw DimensionError("Ck", "must have at least one row (control)");
    if (n_measured_disturbances < 0 || n_measured_disturbances > nin)
      throw DimensionError("n_measured_disturbances", "must be in [0, Bk.cols()]");
    require_finite("Ak", Ak);
    require_finite("Bk", Bk);
    require_finite("Ck", Ck);
    require_finite("Dk", Dk);
    if (nk > 0) {
      // ZOH of the balanced realisation, transformed back exactly (powers of
      // two): see "Sampled operation" in the header comment.
      const Vector db = linalg::detail::balance_state<Scalar>(Ak, Bk, Ck);
      const Vector dbi = db.cwiseInverse();
      const Matrix Akb = dbi.asDiagonal() * Ak * db.asDiagonal();
      const Matrix Bkb = dbi.asDiagonal() * Bk;
      const auto z = discretize::zoh(Akb, Bkb, h);
      Phi_ = db.asDiagonal() * z.Ad * dbi.asDiagonal();
      Gamma_ = db.asDiagonal() * z.Bd;
    } else {
      Phi_.resize(0, 0);
      Gamma_.resize(0, nin);
    }
    Ck_ = Ck;
    Dk_ = Dk;
    ny_ = nin - n_measured_disturbances;
    this->set_measurement_size(ny_);
    xk_ = Vector::Zero(nk);
    xk_next_ = Vector::Zero(nk);
    yin_ = Vector::Zero(nin);
    this->mutable_diagnostics().phase = "output feedback";
  }

  /// From a design; the last n_measured_disturbances measurements of the
  /// design are read from in.disturbance.
  HinfController(const HinfDesign<Scalar>& design, Scalar h, Eigen::Index n_measured_disturbances)
      : HinfController(design.Ak, design.Bk, design.Ck, design.Dk, h, n_measured_disturbances) {}

  const char* name() const noexcept override { return "Hinf"; }
  Scalar sampling_period() const noexcept { return h_; }
  /// Controller state xk(t_i) (at the next update: the state it will use).
  const Vector& controller_state() const noexcept { return xk_; }
  /// e^{Ak h} and int_0^h e^{Ak t} dt Bk.
  const Matrix& discrete_A() const noexcept { return Phi_; }
  const Matrix& discrete_B() const noexcept { return Gamma_; }

 protected:
  void compute_control(const Input& in, Eigen::Ref<Vector> u) override {
    yin_.head(ny_) = in.measurement;
    yin_.tail(yin_.size() - ny_) = in.disturbance;
    u.noalias() = Ck_ * xk_;
    u.noalias() += Dk_ * yin_;
    xk_next_.noalias() = Phi_ * xk_;
    xk_next_.noalias() += Gamma_ * yin_;
    xk_.swap(xk_next_);
  }
  void fallback_control(const Input&, Eigen::Ref<Vector> u) override {
    u.setZero();
    xk_.setZero();
  }
  void do_reset() override { xk_.setZero(); }

 private:
  Scalar h_;
  Eigen::Index ny_ = 0;
  Matrix Phi_, Gamma_, Ck_, Dk_;
  Vector xk_, xk_next_, yin_;
};

}  // namespace baseline
}  // namespace adastab
