// adastab/control/lyapunov_switching.hpp -- semi-active adaptive stabilisation
// by Lyapunov switching (thesis Sec. 3.4, Algorithm 3.5, Eqs. (3.69)-(3.99)).
//
// Plant (Eq. 3.69), continuous time, bilinear in the control:
//     x' = A x + sum_j u_j B_j x + B_z z,        u_j in [u_min_j, u_max_j].
// The control set is mapped to [-1, 1]^m by Eq. (3.70),
//     uh_j = (2 u_j - (u_max_j + u_min_j)) / (u_max_j - u_min_j),
// i.e. u_j = c_j + h_j uh_j with c = (u_max + u_min)/2, h = (u_max - u_min)/2,
// so that the normalised plant is x' = (A + sum c_j B_j) x + sum uh_j (h_j B_j) x.
// (The thesis' Eq. (3.71) keeps the names A, B_j for these.) The closed-loop
// matrix of the base control, A0 = A + sum_j u0_j B_j, is the same in both
// units, and because h_j > 0 the sign of the switching function is too.
//
// Disturbance model (Eq. 3.75), from a ParametricDisturbanceModel evaluated
// at the measured parameters gamma_i: x_z' = F x_z, z~ = C_z x_z,
// x_z(t_i) = x_z0(gamma_i); E = B_z C_z. Augmented system with alpha shift
// (Eq. 3.86): A~ = [[A0 + alpha I, E], [0, F + alpha I]], Q~ = blkdiag(Q, 0),
// B~_j = blkdiag(B_j, 0). The law (Eq. 3.99, Alg. 3.5 step 6):
//     uh_j = -sgn(y' P B~_j y),  y = [x; x_z0],  A~' P + P A~ + Q~ = 0.
//
// Block structure (derived here). With P = [[P11, P12],
// [P12', P22]], only the (1,1) block of B~_j is non-zero, so
//     y' P B~_j y = x' P11 B_j x + x_z' P12' B_j x = a' (B_j x),
//     a = P11 x + P12 x_z                       (no factor 2; P22 never used)
// and the blocks of the Lyapunov equation give
//     (1,1): (A0 + alpha I)' P11 + P11 (A0 + alpha I) + Q = 0
//            <=> A0' P11 + P11 (A0 + 2 alpha I) + Q = 0,
//     (1,2): (A0 + alpha I)' P12 + P12 (F + alpha I) + P11 E = 0
//            <=> A0' P12 + P12 (F + 2 alpha I) = -P11 E.
// So alpha can be moved entirely to the small (n_z) side of the Sylvester
// equation: its big side A0' is alpha-independent and its real Schur form
// A0' = V S V' is computed once at construction. P11 does depend on alpha (but
// not on F): it is cached per alpha (a small slot cache, the base slot
// alpha0 = -alpha_margin filled at construction); a new alpha costs one
// plant-sized Lyapunov solve on the cached Schur form (O(n^3), no
// allocation). Per update: a real Schur form of F (n_z x n_z, preallocated),
// the quasi-triangular sweep S Z + Z (R + 2 alpha I) = -V' P11 B_z C_z W with
// F = W R W', and a = P11 x + V Z W' x_z: O(n_z^3 + n^2 n_z + n n_z^2 + m n^2).
//
// Alpha (Theorem 3.3, docs/interpretations.md#discrete-and-continuous-alpha-shift): alpha_i = -(max(0, max Re
// lambda(F)) + alpha_margin). A cached alpha_c is reused when it keeps
// Theorem 3.3's condition with an effective margin -max(0, Re) - alpha_c
// within alpha_tolerance * alpha_margin of the requested one.
//
// Value at a zero switching function (docs/interpretations.md#switching-at-zero): uh_j = u0h_j (the
// base control). Optional dead band: |s_j| <= dead_band * ||a|| ||B_j x||
// (the cosine of the angle between a and B_j x, dimensionless) gives the base
// control (DeadBandMode::BaseControl) or keeps the channel's previous value
// (DeadBandMode::Hold, hysteresis).
//
// Fallbacks (never NaN): no model -> plant-only law (P12 = 0, alpha0),
// reported as NoDisturbanceModel; a model that throws or returns non-finite
// matrices, a Schur form that does not converge, or a numerically singular
// block solve -> plant-only law, reported as SolverFailed. fallback_control()
// (used by the base class when a control is non-finite) is u0.
// See docs/controllers_lyapunov_switching.md.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "adastab/control/adaptive_controller.hpp"
#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/identify/parametric.hpp"
#include "adastab/linalg/lyapunov.hpp"
#include "adastab/linalg/schur.hpp"

namespace adastab {

/// Eq. (3.70): the physical control u in [u_min, u_max] mapped to [-1, 1].
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, 1> normalise_control(
    const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& u,
    const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& u_min,
    const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& u_max);

/// Inverse of Eq. (3.70): uh in [-1, 1] mapped to [u_min, u_max].
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, 1> denormalise_control(
    const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& uh,
    const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& u_min,
    const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& u_max);

/// Which computation of the Lyapunov solution an update uses.
enum class LyapunovSwitchingPath {
  Structured,  ///< cached P11(alpha) + per-update Sylvester for P12 (default)
  Naive,       ///< full augmented Lyapunov equation of order n + n_z per update (reference)
};

/// What a channel does inside the dead band.
enum class DeadBandMode {
  BaseControl,  ///< apply the base control u0_j
  Hold,         ///< keep the channel's previous control (hysteresis)
};

template <typename Scalar>
struct LyapunovSwitchingOptions {
  /// alpha = -(max(0, max Re lambda(F)) + alpha_margin); > 0, in 1/(time unit of A).
  Scalar alpha_margin = Scalar(0.01);
  /// Reuse a cached alpha whose effective margin is within alpha_tolerance *
  /// alpha_margin of alpha_margin; in [0, 1). 0: recompute P11 whenever alpha changes.
  Scalar alpha_tolerance = Scalar(0.1);
  /// Number of cached alphas (P11 blocks) besides the base alpha0 = -alpha_margin; >= 1.
  int alpha_cache_slots = 4;
  /// Relative dead band in [0, 1): channel j is in the band when
  /// |s_j| <= dead_band * ||a|| * ||B_j x||. 0: only an exactly zero s_j.
  Scalar dead_band = Scalar(0);
  DeadBandMode dead_band_mode = DeadBandMode::BaseControl;
  LyapunovSwitchingPath path = LyapunovSwitchingPath::Structured;
};

/// Semi-active Lyapunov switching controller (Algorithm 3.5).
template <typename Scalar>
class LyapunovSwitching final : public AdaptiveController<Scalar> {
  using Base = AdaptiveController<Scalar>;

 public:
  using typename Base::Input;
  using typename Base::Matrix;
  using typename Base::Vector;
  using Model = identify::ParametricDisturbanceModel<Scalar>;
  using Options = LyapunovSwitchingOptions<Scalar>;
  using IndexVector = Eigen::Matrix<Eigen::Index, Eigen::Dynamic, 1>;

  /// @param A      n x n plant matrix (Eq. 3.69)
  /// @param B      m control matrices B_j (n x n each), in physical control units
  /// @param B_z    n x n_d disturbance input (n_d = model->output_dim(); any n x k without a model)
  /// @param u_min  m lower control limits (physical units)
  /// @param u_max  m upper control limits, u_max > u_min componentwise
  /// @param Q      n x n symmetric positive semidefinite weight (Eq. 3.73)
  /// @param u0     base constant control u0* in PHYSICAL units, u_min <= u0 <= u_max;
  ///               A + sum_j u0_j B_j must be Hurwitz (Assumption 3.5). Use
  ///               denormalise_control() for a u0* given in [-1, 1]^m.
  /// @param model  continuous parametric disturbance model, or nullptr (plant-only law)
  /// @throws DimensionError, InvalidArgument naming the argument; NotWellPosedError
  ///         naming "u0" when A + sum u0_j B_j is not Hurwitz.
  LyapunovSwitching(const Matrix& A, const std::vector<Matrix>& B, const Matrix& B_z, const Vector& u_min,
                    const Vector& u_max, const Matrix& Q, const Vector& u0,
                    std::shared_ptr<const Model> model = nullptr, const Options& options = Options());

  const char* name() const noexcept override;

  // --- accessors -------------------------------------------------------------
  /// Switching functions s_j = y' P B~_j y of the last update (physical B_j).
  const Vector& switching_function() const noexcept { return s_; }
  /// a = P11 x + P12 x_z of the last update (first block row of P y), so that
  /// s_j = a' B_j x; the dead band is relative to ||a|| ||B_j x||.
  const Vector& costate() const noexcept { return a_; }
  /// Last control in [-1, 1]^m (Eq. 3.70).
  const Vector& normalised_control() const noexcept { return uh_; }
  /// Base control u0* in physical units and normalised.
  const Vector& base_control() const noexcept { return u0_; }
  const Vector& base_control_normalised() const noexcept { return u0h_; }
  /// A + sum_j u0_j B_j.
  const Matrix& base_closed_loop() const noexcept { return A0_; }
  /// Alpha of the last update (alpha0 = -alpha_margin for the plant-only law).
  Scalar alpha() const noexcept { return alpha_; }
  /// max Re lambda(F) of the last disturbance model (0 when none).
  Scalar spectral_abscissa() const noexcept { return abscissa_; }
  /// Alphas for which P11 had to be computed after construction.
  long long alpha_cache_misses() const noexcept { return misses_; }
  LyapunovSwitchingPath path() const noexcept { return opt_.path; }
  const Options& options() const noexcept { return opt_; }
  /// P11 of the last update's alpha (structured: the cached slot; naive: the
  /// top-left block of the full solution). Allocates.
  Matrix plant_block() const;
  /// P12 of the last update (n x n_z; zero when the plant-only law was used). Allocates.
  Matrix coupling_block() const;

 protected:
  void compute_control(const Input& in, Eigen::Ref<Vector> u) override;

  void fallback_control(const Input&, Eigen::Ref<Vector> u) override;

  void do_reset() override;

 private:
  struct Slot {
    Scalar alpha = Scalar(0);
    Matrix P11;  // n x n
    Matrix K1;   // V' P11 B_z (n x n_d)
    long long stamp = 0;
    long long generation = 0;  // bumped when P11 is (re)computed
    bool valid = false;
  };

  // --- construction helpers --------------------------------------------------
  static linalg::RealSchurFactor<Scalar> validate_and_close(const Matrix& A, const std::vector<Matrix>& B,
                                                            const Matrix& B_z, const Vector& u_min,
                                                            const Vector& u_max, const Matrix& Q,
                                                            const Vector& u0, const Model* model,
                                                            const Options& opt);

  /// P11(alpha) and K1 = V' P11 B_z into slot k. No allocation.
  bool fill_slot(int k, Scalar alpha);

  /// Slot for the spectral abscissa r of F (Theorem 3.3 with the margin
  /// option); fills a slot on a miss (P11 only when `compute_p11`). Slot 0
  /// holds the base alpha0 and is never evicted. -1 on failure.
  int select_slot(Scalar r, bool compute_p11);

  /// Evaluates the model and writes a = P11 x + P12 x_z. False -> plant-only law.
  bool disturbance_term(const Input& in);

  /// max Re and max |.| of the eigenvalues of the quasi-triangular R.
  void spectrum(const Matrix& R);

  /// Reference path: the full augmented Lyapunov equation (allocates).
  bool naive_term(Scalar re);

  /// u_j = -sgn(a' B_j x) in normalised units, with the zero/dead-band rule.
  void switching_law(Eigen::Ref<Vector> u);

  std::shared_ptr<const Model> model_;
  Options opt_;
  linalg::RealSchurFactor<Scalar> factor_;  // of A0' (construction only)
  Eigen::Index n_ = 0, m_ = 0, nz_ = 0, nd_ = 0;
  Matrix Bstack_, Bz_, Q_, A0_;
  Vector u_min_, u_max_, center_, half_, u0_, u0h_;
  // big side
  Matrix V_, S_, RL_, QhJ_, VJt_;
  IndexVector sb_, rlb_;
  Eigen::Index nsb_ = 0, nrlb_ = 0;
  // alpha cache
  std::vector<Slot> slots_;
  Scalar alpha0_ = Scalar(0), alpha_ = Scalar(0);
  int current_slot_ = 0;
  long long clock_ = 0, misses_ = 0;
  Matrix P11_naive0_, Pfull_;
  // small side / per-update workspace
  Matrix F_, Cz_, CW_, Z_, Xw_, tmp_nn_;
  Vector xz_, wz_, zz_, x_, a_, v_, Bx_, s_, uh_, uh_prev_;
  IndexVector rb_;
  Eigen::RealSchur<Matrix> schur_;
  Eigen::Index nrb_ = 0;
  Matrix F_prev_, Cz_prev_;
  bool have_small_ = false, have_Z_ = false;
  int z_slot_ = -1;
  long long z_generation_ = -1;
  Scalar abscissa_ = Scalar(0), radius_ = Scalar(0);
  bool last_used_model_ = false;
};

}  // namespace adastab

#include "adastab/control/lyapunov_switching_impl.hpp"  // bodies: other Scalar types instantiate implicitly
namespace adastab {
extern template Eigen::VectorXd normalise_control<double>(const Eigen::Ref<const Eigen::VectorXd>&,
                                                          const Eigen::Ref<const Eigen::VectorXd>&,
                                                          const Eigen::Ref<const Eigen::VectorXd>&);
extern template Eigen::VectorXd denormalise_control<double>(const Eigen::Ref<const Eigen::VectorXd>&,
                                                            const Eigen::Ref<const Eigen::VectorXd>&,
                                                            const Eigen::Ref<const Eigen::VectorXd>&);
extern template class LyapunovSwitching<double>;
}  // namespace adastab
