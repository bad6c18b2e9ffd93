// adastab/control/ar_lqr_infinite.hpp -- infinite-horizon AR-LQR with alpha
// shift (thesis Sec. 3.3, Algorithm 3.4, Eqs. (3.38)-(3.47); Remark 3.3,
// Eq. (3.68)).
//
// Per sampling instant t_i (Algorithm 3.4):
//  1. the disturbance samples z(t_i) feed the sliding AR identifier
//     (Algorithm 3.1, one identify::SlidingArIdentifier per channel, stacked
//     block-diagonally: A_z = blkdiag(A_z1, ...), C_z picks the newest sample of
//     each channel, x_z = the newest samples, Eq. (3.18));
//  2. until every channel has S_min samples: the plant LQR u = -K x, K from the
//     DARE of (Ad, Bd, Q, R) (steps 12-13), reported as IdentificationNotReady;
//  3. rho = rho(A_z), exact, from the real Schur forms the structured gain
//     needs anyway (Gelfand's bound ||A_z^k||^(1/k) of Eq. (3.68) is not
//     offered: for the non-normal companion matrices it overestimates a
//     stable rho of 0.9-0.98 by 27-79 per cent at k = 8 with the inf-norm,
//     which puts alpha below alpha_min on every update); alpha = 1 if
//     rho < beta, else alpha = beta / rho (the shift applies whenever
//     rho >= beta, so that alpha < min(1, 1/rho), Theorem 3.2);
//  4. the gain of the DARE with decay (3.46) for the augmented model (3.24),
//     K~ = [K_x, K_z], and u = -K_x x - K_z x_z (Eq. (3.47)).
//
// Plant stability of the shifted gain. DARE(alpha Ad, alpha Bd) only makes
// alpha (Ad - Bd K_x) stable, i.e. rho(Ad - Bd K_x) < 1 / alpha (Remark 3.1),
// not rho(Ad - Bd K_x) < 1. For damped mechanical plants the closed loop is
// stable in practice (none of 3000 random damped plants was destabilised),
// but not in general: Ad = [[1.8, -1.5], [0.6, -0.1]] (eigenvalues 0.9,
// 0.8), Bd = [-2.4; -2.2], Q = I, R = 1 gives rho(Ad - Bd K_x) = 1.099 at
// alpha = 0.85 (312 of 20000 random stable plants are destabilised by some
// alpha of the default grid). The closed-loop radius of every alpha entry is
// therefore computed at construction (from the Schur factor of Acl that the
// structured path needs anyway), and an update never applies a plant gain
// whose closed loop is unstable: it applies the nearest alpha ABOVE the
// required one whose gain is stabilising (alpha = 1, the plant LQR, always
// is), reported as FallbackReason::DestabilisingGain;
// diagnostics().closed_loop_radius is rho(Ad - Bd K_x) of the applied gain.
// The check costs one table look-up per update. The raised alpha no longer
// satisfies alpha rho <= beta; the feedforward K_z still exists while
// alpha^2 lambda_i(Acl) mu_j(A_z) != 1 (the Stein equation below), otherwise
// the update reports SolverFailed (last valid law). K_z does not enter the
// plant's closed loop (x_z is exogenous). On the naive path the augmented DARE
// at the raised alpha has no stabilising solution when alpha rho(A_z) > 1
// (the disturbance block is unreachable): that update, too, keeps the last
// valid law (SolverFailed).
//
// Structured path (default). Writing the augmented DARE (3.46) in blocks
// P~ = [[P11, P12], [P12', P22]], E = Bzd C_z, F = A_z,
// G = R + alpha^2 Bd' P11 Bd:
//    P11 = DARE(alpha Ad, alpha Bd, Q, R)          (independent of the model),
//    K_x = alpha^2 G^-1 Bd' P11 Ad,   Acl = Ad - Bd K_x,
//    P12 = alpha^2 Acl' (P11 E + P12 F)            (Stein-Sylvester equation),
//    K_z = alpha^2 G^-1 Bd' (P11 E + P12 F);        P22 is never needed.
// Per alpha, P11, K_x, G and the real Schur form Acl = U T U' are computed
// once and cached. Per update only P12 is solved: with Y = U' P12 and the
// real Schur form of each channel's companion matrix A_zj = V_j S_j V_j'
// (computed into preallocated Eigen::RealSchur objects, one per order),
//    Yh_j - (alpha^2 T') Yh_j S_j = alpha^2 T' U' P11 Bzd_j e1' V_j,
// a Bartels-Stewart sweep over two quasi-triangular operands with 1x1, 2x2
// or 4x4 diagonal systems, O(n^2 n_z + n n_z^2); then with Eh_j = Yh_j S_j
// (formed during the sweep) P12_j A_zj = U Eh_j V_j', and
//    K_z,j = alpha^2 G^-1 Bd' P11 Bzd_j e1' + (alpha^2 G^-1 Bd' U) Eh_j V_j'.
// The channels decouple (A_z block diagonal). Cost per update O(n^2 n_z +
// m n n_z + n_max^3) instead of a DARE of order n + n_z.
//
// Alpha policies (options.alpha_policy):
//  * Cached (default): alpha is rounded DOWN onto the grid {1} and
//    1 - alpha_k = (1 - beta) r^(k - k0), r = alpha_grid_growth, k = 0..K,
//    r^-k0 ~ 1/10 (the grid starts at 1 - alpha_0 ~ (1 - beta) / 10, for
//    beta <= rho < 1, and passes through beta), alpha_K >= alpha_min; the smaller alpha keeps
//    alpha rho <= beta < 1 (Theorem 3.2). The grid is uniform in
//    log(1 - alpha) because the discount horizon 1 / (1 - alpha^2) is what the
//    law depends on: a grid uniform in alpha (q^k) rounds alpha = 0.999
//    (beta = 0.999, rho = 1: a periodic disturbance) down to 0.99, a horizon
//    ten times shorter (measured on the building of Sec. 5.2: J_x 1659 vs
//    176 J s with the exact alpha). Every grid
//    point is solved at construction, so update() never solves a DARE and
//    never allocates. A required alpha below alpha_min (rho > beta/alpha_min)
//    is a cache miss: the last valid law is kept (AlphaBelowMinimum). The grid
//    has at most max_alpha_grid_size points beside alpha = 1 (an
//    alpha_grid_growth near 1 would otherwise mean thousands of DAREs and
//    their storage at construction: growth 1.001 gave 3999 points);
//    a larger grid is rejected (InvalidArgument naming
//    options.alpha_grid_growth).
//  * Exact: alpha = beta / rho exactly; the plant-sized DARE is re-solved
//    whenever alpha changes (linalg::solve_dare takes no initial guess, so it
//    is not warm-started). This ALLOCATES and costs a DARE per alpha change;
//    alpha = 1 (stable models) is cached and allocation-free. alpha_min is
//    honoured as in Cached (a required alpha below it keeps the last valid
//    law, AlphaBelowMinimum), and the same grid is solved at construction so that
//    a computed gain whose closed loop is unstable falls back to the nearest
//    stabilising grid entry above its alpha (DestabilisingGain).
//
// Naive path (options.path = Naive, the reference): the augmented DARE of
// order n + n_z is solved by linalg::solve_dare every update. It allocates.
//
// Fallbacks (never NaN): identification not ready -> plant LQR; a failed
// solve (naive DARE, Exact-mode DARE, Schur iteration of A_z, a singular
// diagonal block) or a non-finite gain -> the last valid law (K_x, K_z and
// orders of the last successful update, applied to the current samples), or
// the plant LQR when there is none yet, reported as SolverFailed; a required
// alpha below alpha_min -> the same law, reported as AlphaBelowMinimum.
// Exceptions never leave update(). A non-finite state is
// handled by the base class (last control held). A non-finite disturbance
// sample with a finite state (a dead sensor) applies the plant LQR of Eq.
// (3.29) (NonFiniteDisturbance); the sample is not fed to the identifier and
// the samples before and after the gap are never treated as adjacent: no
// model is used until the identifier's window (capacity + n_max samples)
// holds post-gap samples only (IdentificationNotReady, plant LQR).
//
// Constructor preconditions (argument names): plant.Ad/Bd/Bzd (sizes,
// finite), Q (n x n, symmetric PSD), R (m x m, SPD), options.beta in (0, 1),
// options.alpha_grid_growth > 1 with at most max_alpha_grid_size grid
// points, options.alpha_min in (0, 1], options.riccati.N and
// options.update_riccati.N empty (the cost of Eq. (3.46) has no cross term;
// an n x m N would also not fit the augmented DARE of the naive path),
// options.identifier (count, n_max >= 1,
// min_samples >= n_max + 1, capacity >= min_samples; the identifier itself
// requires min_samples >= 2 n_max + 1 and throws naming "min_samples"), h > 0
// for the continuous constructor; (Ad, Bd) stabilisable and (Ad, Q)
// detectable (solve_dare, NotWellPosedError).
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "adastab/control/adaptive_controller.hpp"
#include "adastab/control/augmented_model.hpp"
#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/identify/multi_channel.hpp"
#include "adastab/linalg/riccati.hpp"
#include "adastab/linalg/schur.hpp"

namespace adastab {
namespace control {

/// How alpha = beta / rho is realised (infinite horizon).
enum class AlphaPolicy {
  Cached,  ///< rounded down onto a precomputed geometric grid (allocation-free)
  Exact,   ///< exact alpha, plant DARE re-solved on change (allocates)
};

template <typename Scalar>
struct ArLqrInfiniteOptions {
  /// Identifier settings (S = capacity, S_min = min_samples, n_max): empty ->
  /// defaults for every channel, one entry -> for every channel, or one per
  /// channel. compute_spectral_radius is ignored (the controller computes rho
  /// from its own Schur forms).
  std::vector<identify::SlidingArOptions<Scalar>> identifier;
  /// Shift threshold and target, alpha = beta / rho when rho >= beta; (0, 1).
  Scalar beta = Scalar(0.99);
  AlphaPolicy alpha_policy = AlphaPolicy::Cached;
  /// Cached policy: 1 - alpha_k = (1 - beta) alpha_grid_growth^k, > 1 (the
  /// applied discount horizon is within this factor of the exact one).
  Scalar alpha_grid_growth = Scalar(1.1);
  /// Smallest alpha applied, both policies (the grid covers
  /// rho <= beta / alpha_min).
  Scalar alpha_min = Scalar(0.8);
  ArLqrPath path = ArLqrPath::Structured;
  /// Options of the DAREs solved at construction (alpha is set per grid
  /// point; N must be empty).
  linalg::RiccatiOptions<Scalar> riccati;
  /// Options of the DAREs solved inside update() (Exact policy, Naive path;
  /// N must be empty).
  linalg::RiccatiOptions<Scalar> update_riccati;
};

template <typename Scalar>
class ArLqrInfinite final : public AdaptiveController<Scalar> {
  using Base = AdaptiveController<Scalar>;

 public:
  using Vector = typename Base::Vector;
  using Matrix = typename Base::Matrix;
  using Input = typename Base::Input;
  using Options = ArLqrInfiniteOptions<Scalar>;
  using Plant = DiscretePlant<Scalar>;

  /// Largest number of alpha grid points beside alpha = 1 (DAREs solved at
  /// construction); the default grid has about 80.
  static constexpr int max_alpha_grid_size = 1000;

  /// Discrete plant (Eq. (3.21)).
  template <typename DQ, typename DR>
  ArLqrInfinite(const Plant& plant, const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
                const Options& options = Options())
      : Base(checked(plant).states(), plant.inputs(), plant.channels(), 0),
        plant_(plant),
        opt_(options),
        ident_(init_identifier(plant, options)) {
    init(Matrix(Q), Matrix(R));
  }

  /// Continuous plant x' = A x + B u + Bz z, discretised once by zoh with h.
  template <typename DA, typename DB, typename DZ, typename DQ, typename DR>
  ArLqrInfinite(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DZ>& Bz,
                Scalar h, const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
                const Options& options = Options())
      : ArLqrInfinite(Plant::from_continuous(A, B, Bz, h), Q, R, options) {}

  const char* name() const noexcept override;
  const Plant& plant() const noexcept { return plant_; }
  const Options& options() const noexcept { return opt_; }
  /// The plant LQR gain (alpha = 1, no disturbance model).
  const Matrix& plant_gain() const noexcept { return entries_[0].Kx; }
  /// The grid alpha_k (k = 0..K, alpha_0 = 1), both policies.
  std::vector<Scalar> alpha_grid() const;
  /// rho(Ad - Bd K_x) of each grid entry's gain (same order as alpha_grid();
  /// NaN where the entry's DARE failed).
  std::vector<Scalar> grid_closed_loop_radii() const;
  /// The identifier (read-only).
  const identify::MultiChannelArIdentifier<Scalar>& identifier() const noexcept { return ident_; }
  /// DARE solves performed inside update() (Exact policy / Naive path).
  long long update_solves() const noexcept { return update_solves_; }

 protected:
  void compute_control(const Input& in, Eigen::Ref<Vector> u) override;

  void fallback_control(const Input& in, Eigen::Ref<Vector> u) override;

  void do_reset() override;

  /// Dead disturbance sensor: the plant LQR (3.29); the window is marked.
  void state_feedback_fallback(const Input& in, Eigen::Ref<Vector> u) override;

 private:
  struct Entry {
    Scalar alpha = Scalar(1);
    bool valid = false;
    Scalar closed_loop_radius = std::numeric_limits<Scalar>::quiet_NaN();  ///< rho(Ad - Bd Kx)
    bool stabilising = false;  ///< closed_loop_radius < 1
    Matrix Kx;   ///< m x n
    Matrix Ta;   ///< alpha^2 T, T the real Schur factor of Acl = Ad - Bd Kx
    std::vector<Eigen::Index> starts;  ///< diagonal block starts of T + sentinel n
    Matrix Hc;   ///< alpha^2 T' U' P11 Bzd (n x n_d)
    Matrix L1;   ///< alpha^2 G^-1 Bd' P11 Bzd (m x n_d)
    Matrix L2;   ///< alpha^2 G^-1 Bd' U (m x n)
  };

  const Matrix& current_Kx() const {
    return kx_src_ < 0 ? naive_Kx_ : entries_[static_cast<std::size_t>(kx_src_)].Kx;
  }

  static const Plant& checked(const Plant& p);

  static identify::MultiChannelArIdentifier<Scalar> init_identifier(const Plant& plant, const Options& o);

  void init(const Matrix& Q, const Matrix& R);

  Entry make_entry(Scalar alpha, const linalg::RiccatiOptions<Scalar>& ropt) const;

  /// 0 for alpha >= 1; else Cached: index of the grid point alpha_k <= alpha
  /// (largest such), Exact: the exact slot. False when alpha < alpha_min or
  /// (Cached) below the grid.
  bool select_alpha(Scalar alpha, Eigen::Index& k) const;

  /// Index of the largest grid alpha_k <= alpha (k >= 1); false if none.
  bool grid_index(Scalar alpha, Eigen::Index& k) const;

  /// The nearest valid stabilising grid entry with alpha_k > alpha.
  Eigen::Index stabilising_above(Scalar alpha) const;

  bool ensure_exact_entry(Scalar alpha);

  void fill_model_diagnostics(typename Base::Diagnostics& d);

  /// Real Schur form of every channel's companion matrix (into S_, V_) and
  /// rho(A_z) into rho_used_. False if a QR iteration fails.
  bool factor_models();

  /// The structured update for the cached alpha entry e (see header).
  bool structured_gain(const Entry& e);

  /// The naive reference: augmented DARE (3.46) of order n + n_z.
  bool naive_gain(Scalar alpha);

  void apply_plant(const Input& in, Eigen::Ref<Vector> u, FallbackReason why, const char* phase);

  /// The last valid law on the current samples, or the plant LQR.
  void apply_last(const Input& in, Eigen::Ref<Vector> u, const char* phase,
                  FallbackReason why = FallbackReason::SolverFailed);

  Plant plant_;
  Options opt_;
  identify::MultiChannelArIdentifier<Scalar> ident_;
  std::vector<identify::SlidingArOptions<Scalar>> chan_opts_;
  std::vector<Eigen::Index> nmax_;
  Eigen::Index nz_max_ = 0, nz_ = 0, grid_size_ = 1, exact_slot_ = 0;
  /// raise_[k]: k, or for a valid grid entry whose gain destabilises the
  /// plant the nearest valid stabilising entry above it (smaller index).
  std::vector<Eigen::Index> raise_;
  int grid_k0_ = 0;  // Cached grid: index offset of alpha = beta (see select_alpha)
  Matrix Q_, R_;
  std::vector<Entry> entries_;
  int kx_src_ = 0;  ///< entry whose K_x the current law uses; -1: naive_Kx_
  Matrix naive_Kx_;
  // Per-update workspaces.
  Matrix Yh_, Eh_, LE_, Kz_;
  std::vector<Matrix> S_, V_;
  std::vector<Eigen::RealSchur<Matrix>> schur_;
  std::vector<Matrix> companion_, eye_;
  Scalar rho_used_ = Scalar(0), alpha_ = Scalar(1), rho_cl_ = Scalar(0);
  // Last valid law.
  bool has_last_ = false;
  Matrix last_Kx_, last_Kz_;
  std::vector<Eigen::Index> last_orders_;
  Scalar last_alpha_ = Scalar(1), last_rho_cl_ = Scalar(0);
  Eigen::Index last_nz_ = 0;
  /// Updates still to come before the identifier's window holds no sample
  /// from before a disturbance gap (0: no gap in the window).
  Eigen::Index gap_wait_ = 0, gap_span_ = 0;
  detail::ArDisturbanceHistory<Scalar> history_;
  long long update_solves_ = 0;
};

}  // namespace control
}  // namespace adastab

#include "adastab/control/ar_lqr_infinite_impl.hpp"  // bodies: other Scalar types instantiate implicitly
namespace adastab { namespace control { extern template class ArLqrInfinite<double>; } }
