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
//  3. rho = rho(A_z) (or Gelfand's bound ||A_z^k||_inf^(1/k) >= rho, Eq. (3.68),
//     with use_gelfand_bound); alpha = 1 if rho < beta, else alpha = beta / rho
//     (thesis-notes item 4: shift whenever rho >= beta, so that
//     alpha < min(1, 1/rho), Theorem 3.2);
//  4. the gain of the DARE with decay (3.46) for the augmented model (3.24),
//     K~ = [K_x, K_z], and u = -K_x x - K_z x_z (Eq. (3.47)).
//
// Structured path (default; DESIGN.md section 5). Writing the augmented DARE
// (3.46) in blocks P~ = [[P11, P12], [P12', P22]], E = Bzd C_z, F = A_z,
// G = R + alpha^2 Bd' P11 Bd (transposes as thesis-notes item 3):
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
//    is a cache miss: the last valid law is kept (SolverFailed).
//  * Exact: alpha = beta / rho exactly; the plant-sized DARE is re-solved
//    whenever alpha changes (linalg::solve_dare takes no initial guess, so it
//    is not warm-started). This ALLOCATES and costs a DARE per alpha change;
//    alpha = 1 (stable models) is cached and allocation-free.
//
// Naive path (options.path = Naive, the reference): the augmented DARE of
// order n + n_z is solved by linalg::solve_dare every update. It allocates.
//
// Fallbacks (never NaN): identification not ready -> plant LQR; a failed
// solve (naive DARE, Exact-mode DARE, Schur iteration of A_z, a singular
// diagonal block), a cache miss or a non-finite gain -> the last valid law
// (K_x, K_z and orders of the last successful update, applied to the current
// samples), or the plant LQR when there is none yet; reported as
// SolverFailed. Exceptions never leave update(). Non-finite inputs are
// handled by the base class (last control held; the sample is not fed to
// the identifier).
//
// Constructor preconditions (argument names): plant.Ad/Bd/Bzd (sizes,
// finite), Q (n x n, symmetric PSD), R (m x m, SPD), options.beta in (0, 1),
// options.alpha_grid_growth > 1, options.alpha_min in (0, 1],
// options.gelfand_power >= 1, options.identifier (count, n_max >= 1,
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
  /// Cached policy: smallest grid point (grid covers rho <= beta / alpha_min).
  Scalar alpha_min = Scalar(0.8);
  /// Use Gelfand's bound ||A_z^k||_inf^(1/k) (>= rho) instead of rho, Eq. (3.68).
  bool use_gelfand_bound = false;
  /// k of the Gelfand bound (>= 1; computed by repeated squaring).
  int gelfand_power = 8;
  ArLqrPath path = ArLqrPath::Structured;
  /// Options of the DAREs solved at construction (alpha is set per grid point).
  linalg::RiccatiOptions<Scalar> riccati;
  /// Options of the DAREs solved inside update() (Exact policy, Naive path).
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
  /// Cached policy: the grid alpha_k (k = 0..K); Exact: {1}.
  std::vector<Scalar> alpha_grid() const;
  /// The identifier (read-only).
  const identify::MultiChannelArIdentifier<Scalar>& identifier() const noexcept { return ident_; }
  /// DARE solves performed inside update() (Exact policy / Naive path).
  long long update_solves() const noexcept { return update_solves_; }

 protected:
  void compute_control(const Input& in, Eigen::Ref<Vector> u) override;

  void fallback_control(const Input& in, Eigen::Ref<Vector> u) override;

  void do_reset() override;

 private:
  struct Entry {
    Scalar alpha = Scalar(1);
    bool valid = false;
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

  /// Cached: index of the grid point alpha_k <= alpha (largest such); Exact:
  /// 0 for alpha == 1, else 1. False when alpha < alpha_min (Cached).
  bool select_alpha(Scalar alpha, Eigen::Index& k) const;

  bool ensure_exact_entry(Scalar alpha);

  void fill_model_diagnostics(typename Base::Diagnostics& d);

  /// Real Schur form of every channel's companion matrix (into S_, V_) and
  /// rho (or Gelfand's bound) into rho_used_. False if a QR iteration fails.
  bool factor_models();

  /// ||H^k||_inf^(1/k), Eq. (3.68), by repeated squaring in preallocated buffers.
  Scalar gelfand(const Matrix& H, Eigen::Index nj);

  /// The structured update for the cached alpha entry e (see header).
  bool structured_gain(const Entry& e);

  /// The naive reference: augmented DARE (3.46) of order n + n_z.
  bool naive_gain(Scalar alpha);

  void apply_plant(const Input& in, Eigen::Ref<Vector> u, FallbackReason why, const char* phase);

  /// The last valid law on the current samples, or the plant LQR.
  void apply_last(const Input& in, Eigen::Ref<Vector> u, const char* phase);

  Plant plant_;
  Options opt_;
  identify::MultiChannelArIdentifier<Scalar> ident_;
  std::vector<identify::SlidingArOptions<Scalar>> chan_opts_;
  std::vector<Eigen::Index> nmax_;
  Eigen::Index nz_max_ = 0, nz_ = 0, grid_size_ = 1;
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
  Matrix powA_, powR_, powT_;
  Scalar rho_used_ = Scalar(0), rho_exact_ = Scalar(0), alpha_ = Scalar(1);
  // Last valid law.
  bool has_last_ = false;
  Matrix last_Kx_, last_Kz_;
  std::vector<Eigen::Index> last_orders_;
  Scalar last_alpha_ = Scalar(1);
  Eigen::Index last_nz_ = 0;
  detail::ArDisturbanceHistory<Scalar> history_;
  long long update_solves_ = 0;
};

}  // namespace control
}  // namespace adastab

#include "adastab/control/ar_lqr_infinite_impl.hpp"  // bodies: other Scalar types instantiate implicitly
namespace adastab { namespace control { extern template class ArLqrInfinite<double>; } }
