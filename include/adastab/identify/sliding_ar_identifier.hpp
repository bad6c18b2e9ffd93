// adastab/identify/sliding_ar_identifier.hpp -- Algorithm 3.1 at every sample.
//
// Thesis Sec. 3.1, Algorithm 3.1 (steps 1-7: collect, wait for S_min, trim to
// S; steps 8-18: fit orders 1..n_max, FPE, companion form (3.18)).
//
// Per-sample cost O(n_max^3), independent of S:
//  * With p = n_max and the lag vector phi_k = [z_{k-1} ... z_{k-p}, z_k]',
//    the (p+1)x(p+1) sum G = sum_k phi_k phi_k' over the window's equations
//    k = p .. W-1 (the same common range as fit_ar_fpe) is kept incrementally:
//    the newest equation's outer product is added, the one leaving the window
//    subtracted.
//  * One Cholesky G = L L' serves every order: the normal matrix of order n
//    (Eq. (3.14)) is the leading n x n block of G, so its factor is the
//    leading block of L; with l_n = L(p, 0:n-1)', theta_n solves
//    L_n' theta_n = l_n and R_LSE,n = G_pp - |l_n|^2 (Eq. (3.12)) -- no
//    per-order factorisation, and theta is solved only for the selected order.
//  * FPE_n = sigma2_n (M + n)/(M - n), M = W - p, ties (within
//    tie_tolerance * G_pp / M) -> lowest order, exactly as fit_ar_fpe.
//  * Accuracy: normal equations lose accuracy as eps cond(X)^2 (QR:
//    eps cond(X)); on well-conditioned windows this is far below the
//    statistical error, and tests check agreement with the QR batch fit to
//    1e-9. A lag column whose Cholesky pivot satisfies
//    d_j <= rank_tolerance^2 * G_jj is numerically dependent on the earlier
//    lags: orders > j are excluded (status rank_limited); if even lag 1 is
//    zero the model is AR(1), theta = 0 (status zero_model). Same rule as the
//    batch fit, so a constant window gives AR(1), theta = 1.
//  * Rounding drift of the running sums: every add/subtract contributes an
//    error <= ~eps |phi|^2 per entry. `mass` sums |phi|^2 of all updates since
//    the last exact recomputation, so |G_computed - G| <= c eps mass entrywise;
//    G is recomputed from the ring buffer (O(S n_max^2), amortised O(n_max^2))
//    every `recompute_period` samples (default S) and whenever
//    mass > cancellation_ratio * trace(G) (a large sample leaving the window
//    would otherwise leave cancellation error dominating the remaining small
//    sums). drift_bound() = eps * mass / trace(G) is reported.
//  * Scale: sums are kept for the samples times 2^-e (exact power of two). e is
//    raised (G rescaled exactly by 4^-de) when a sample exceeds 2^40 in scaled
//    units and is re-chosen from the window maximum at each recomputation, so
//    1e-300 .. 1e300 signals neither overflow nor underflow. theta is
//    scale-free; sigma2 and FPE are returned in the signal's units.
//  * No heap allocation in update() after construction (ring buffer, sums,
//    factor, model storage and one Schur workspace per order are preallocated).
//
// Bad input: update(z) with a NaN/Inf z throws adastab::InvalidArgument naming
// "z" and leaves the identifier unchanged (strong guarantee); a controller may
// catch it, or test std::isfinite(z) first and skip the sample.
//
// @throws (constructor) InvalidArgument: "n_max" < 1, "min_samples" < 2 n_max + 1,
//   "capacity" < min_samples, "recompute_period" < 0, "rank_tolerance" not in
//   (0, 1), "tie_tolerance" < 0, "cancellation_ratio" < 4.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <string>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/identify/ar_fit.hpp"
#include "adastab/identify/companion.hpp"

namespace adastab {
namespace identify {

template <typename Scalar>
struct SlidingArOptions {
  Eigen::Index capacity = 220;       ///< S, maximal window length
  Eigen::Index min_samples = 40;     ///< S_min, samples before the first model
  Eigen::Index n_max = 3;            ///< highest AR order
  Eigen::Index recompute_period = 0; ///< exact recomputation period; 0 -> capacity
  Scalar rank_tolerance = default_rank_tolerance<Scalar>();
  Scalar tie_tolerance = Scalar(1000) * std::numeric_limits<Scalar>::epsilon();
  Scalar cancellation_ratio = Scalar(4096);
  bool compute_spectral_radius = true;  ///< false saves the Schur iteration per sample
};

/// The selected model; storage preallocated for n_max, accessors return
/// Eigen blocks (no allocation).
template <typename Scalar>
class ArModel {
 public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using RowVector = Eigen::Matrix<Scalar, 1, Eigen::Dynamic>;

  explicit ArModel(Eigen::Index n_max)
      : theta_(Vector::Zero(n_max)),
        fpe_(Vector::Constant(n_max, std::numeric_limits<Scalar>::infinity())),
        x0_(Vector::Zero(n_max)),
        A_(Matrix::Zero(n_max, n_max)),
        C_(RowVector::Zero(n_max)) {
    if (n_max > 1) A_.bottomLeftCorner(n_max - 1, n_max - 1).setIdentity();
    C_(0) = Scalar(1);
  }

  ArStatus status() const { return status_; }
  bool has_model() const { return status_ != ArStatus::not_ready; }
  Eigen::Index order() const { return order_; }
  Eigen::Index n_max() const { return theta_.size(); }
  /// theta of Eq. (3.11), size order().
  auto theta() const { return theta_.head(order_); }
  /// sigma2 = R_LSE / M of the selected order, in the signal's units squared.
  Scalar sigma2() const { return sigma2_; }
  /// FPE_n for n = 1..n_max (+inf for excluded orders).
  const Vector& fpe() const { return fpe_; }
  Eigen::Index equations() const { return equations_; }
  Eigen::Index max_valid_order() const { return max_valid_; }
  /// rho(A_z); NaN-free; 0 if compute_spectral_radius is off or no model.
  Scalar spectral_radius() const { return rho_; }
  bool spectral_radius_exact() const { return rho_exact_; }
  /// A_z, C_z, x_z0 of Eq. (3.18) for the selected order.
  auto A_z() const { return A_.topLeftCorner(order_, order_); }
  auto C_z() const { return C_.head(order_); }
  auto x_z0() const { return x0_.head(order_); }

 private:
  template <typename>
  friend class SlidingArIdentifier;
  ArStatus status_ = ArStatus::not_ready;
  Eigen::Index order_ = 0, equations_ = 0, max_valid_ = 0;
  Scalar sigma2_ = Scalar(0), rho_ = Scalar(0);
  bool rho_exact_ = true;
  Vector theta_, fpe_, x0_;
  Matrix A_;
  RowVector C_;
};

template <typename Scalar>
class SlidingArIdentifier {
 public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

  explicit SlidingArIdentifier(const SlidingArOptions<Scalar>& options)
      : opt_(validated(options)),
        p_(opt_.n_max),
        period_(opt_.recompute_period == 0 ? opt_.capacity : opt_.recompute_period),
        buf_(Vector::Zero(opt_.capacity)),
        G_(Matrix::Zero(p_ + 1, p_ + 1)),
        L_(Matrix::Zero(p_ + 1, p_ + 1)),
        phi_(Vector::Zero(p_ + 1)),
        sse_(Vector::Zero(p_)),
        model_(p_),
        radius_(p_) {}

  const SlidingArOptions<Scalar>& options() const { return opt_; }
  Eigen::Index size() const { return count_; }
  Eigen::Index capacity() const { return opt_.capacity; }
  bool ready() const { return model_.has_model(); }
  const ArModel<Scalar>& model() const { return model_; }
  /// Relative bound eps * mass / trace(G) on the rounding drift of the sums.
  Scalar drift_bound() const {
    const Scalar tr = G_.trace();
    return tr > Scalar(0) ? std::numeric_limits<Scalar>::epsilon() * mass_ / tr : Scalar(0);
  }
  /// Exact recomputations so far (periodic, cancellation and rescaling).
  long long recomputations() const { return recomputations_; }

  /// Copies the window, oldest first, into out (resized by the caller to size()).
  void copy_window(Eigen::Ref<Vector> out) const {
    require_size("out", out, count_, 1);
    for (Eigen::Index j = 0; j < count_; ++j) out(j) = raw(j);
  }

  /// Forgets all samples.
  void reset() {
    count_ = head_ = 0;
    G_.setZero();
    mass_ = Scalar(0);
    exp_ = 0;
    has_scale_ = false;
    since_ = 0;
    model_.status_ = ArStatus::not_ready;
    model_.order_ = 0;
  }

  /// Algorithm 3.1 for the new sample z(t_i); returns the selected model
  /// (model().has_model() false until S_min samples).
  /// @throws InvalidArgument ("z" not finite; state unchanged).
  const ArModel<Scalar>& update(Scalar z) {
    using std::abs;
    if (!std::isfinite(z)) throw InvalidArgument("z", "must be finite (sample rejected, state unchanged)");
    const Eigen::Index S = opt_.capacity;
    // Keep scaled samples <= 2^40 so squares and sums stay far from overflow.
    if (z != Scalar(0)) {
      int ez = 0;
      (void)std::frexp(z, &ez);
      if (!has_scale_) {
        exp_ = ez;  // G is exactly zero: every earlier sample was zero
        has_scale_ = true;
      } else if (ez - exp_ > 40) {
        rescale(ez);
      }
    }
    if (count_ == S) {
      // The equation with target w_p uses the oldest sample w_0: it leaves.
      load_phi(p_);
      accumulate(Scalar(-1));
      buf_(head_) = z;
      head_ = (head_ + 1) % S;
    } else {
      buf_((head_ + count_) % S) = z;
      ++count_;
    }
    if (count_ >= p_ + 1) {
      load_phi(count_ - 1);
      accumulate(Scalar(1));
    }
    ++since_;
    if (since_ >= period_ || mass_ > opt_.cancellation_ratio * G_.trace()) recompute();
    if (count_ < opt_.min_samples) {
      model_.status_ = ArStatus::not_ready;
      model_.order_ = 0;
      return model_;
    }
    solve();
    return model_;
  }

 private:
  static SlidingArOptions<Scalar> validated(const SlidingArOptions<Scalar>& o) {
    if (o.n_max < 1) throw InvalidArgument("n_max", "must be >= 1");
    if (o.min_samples < 2 * o.n_max + 1)
      throw InvalidArgument("min_samples", "must be >= 2*n_max + 1 (more equations than the "
                                           "highest order; S_min >= n + 1 of Eq. (3.16) is not enough "
                                           "for a finite FPE)");
    if (o.capacity < o.min_samples) throw InvalidArgument("capacity", "must be >= min_samples");
    if (o.recompute_period < 0) throw InvalidArgument("recompute_period", "must be >= 0");
    if (!(o.rank_tolerance > Scalar(0) && o.rank_tolerance < Scalar(1)))
      throw InvalidArgument("rank_tolerance", "must be in (0, 1)");
    if (!(o.tie_tolerance >= Scalar(0)) || !std::isfinite(o.tie_tolerance))
      throw InvalidArgument("tie_tolerance", "must be finite and >= 0");
    if (!(o.cancellation_ratio >= Scalar(4)) || !std::isfinite(o.cancellation_ratio))
      throw InvalidArgument("cancellation_ratio", "must be finite and >= 4");
    return o;
  }

  Scalar raw(Eigen::Index j) const { return buf_((head_ + j) % opt_.capacity); }

  // phi for the equation whose target is the window sample k (k >= p).
  void load_phi(Eigen::Index k) {
    for (Eigen::Index j = 0; j < p_; ++j) phi_(j) = std::ldexp(raw(k - 1 - j), -exp_);
    phi_(p_) = std::ldexp(raw(k), -exp_);
  }

  void accumulate(Scalar sign) {
    // Lower triangle only; the Cholesky reads nothing else.
    for (Eigen::Index c = 0; c <= p_; ++c) {
      const Scalar s = sign * phi_(c);
      for (Eigen::Index r = c; r <= p_; ++r) G_(r, c) += s * phi_(r);
    }
    mass_ += phi_.squaredNorm();
  }

  void rescale(int new_exp) {
    const int d = new_exp - exp_;
    for (Eigen::Index c = 0; c <= p_; ++c)
      for (Eigen::Index r = c; r <= p_; ++r) G_(r, c) = std::ldexp(G_(r, c), -2 * d);
    mass_ = std::ldexp(mass_, -2 * d);
    exp_ = new_exp;
  }

  void recompute() {
    Scalar m(0);
    for (Eigen::Index j = 0; j < count_; ++j) m = std::max(m, std::abs(raw(j)));
    if (m > Scalar(0)) {
      (void)std::frexp(m, &exp_);
      has_scale_ = true;
    } else {
      exp_ = 0;
      has_scale_ = false;
    }
    G_.setZero();
    mass_ = Scalar(0);
    for (Eigen::Index k = p_; k < count_; ++k) {
      load_phi(k);
      accumulate(Scalar(1));
    }
    since_ = 0;
    ++recomputations_;
  }

  void solve() {
    using std::sqrt;
    const Scalar inf = std::numeric_limits<Scalar>::infinity();
    const Eigen::Index M = count_ - p_;
    const Scalar tau2 = opt_.rank_tolerance * opt_.rank_tolerance;
    // Cholesky of the regressor block, column by column, stopping at the
    // first numerically dependent lag; row p (target) alongside.
    Eigen::Index r = 0;
    for (Eigen::Index j = 0; j < p_; ++j) {
      Scalar d = G_(j, j);
      for (Eigen::Index k = 0; k < j; ++k) d -= L_(j, k) * L_(j, k);
      if (!(d > tau2 * G_(j, j))) break;
      const Scalar ljj = sqrt(d);
      L_(j, j) = ljj;
      for (Eigen::Index i = j + 1; i <= p_; ++i) {
        Scalar s = G_(i, j);
        for (Eigen::Index k = 0; k < j; ++k) s -= L_(i, k) * L_(j, k);
        L_(i, j) = s / ljj;
      }
      r = j + 1;
    }
    const Scalar gpp = G_(p_, p_);
    const Scalar floor = opt_.tie_tolerance * gpp / Scalar(M);
    Eigen::Index best = 0;
    Scalar best_fpe = inf;
    Scalar sse = gpp;
    for (Eigen::Index n = 1; n <= p_; ++n) {
      if (n <= r) {
        sse -= L_(p_, n - 1) * L_(p_, n - 1);
        const Scalar s2 = std::max(sse, Scalar(0)) / Scalar(M);
        sse_(n - 1) = s2;
        const Scalar fpe = s2 * Scalar(M + n) / Scalar(M - n);
        model_.fpe_(n - 1) = std::ldexp(fpe, 2 * exp_);
        if (best == 0 || fpe < best_fpe - floor) {
          best = n;
          best_fpe = fpe;
        }
      } else {
        model_.fpe_(n - 1) = inf;
      }
    }
    model_.equations_ = M;
    model_.max_valid_ = r;
    model_.theta_.setZero();
    if (best == 0) {
      model_.status_ = ArStatus::zero_model;
      model_.order_ = 1;
      model_.sigma2_ = std::ldexp(gpp / Scalar(M), 2 * exp_);
      model_.rho_ = Scalar(0);
      model_.rho_exact_ = true;
    } else {
      model_.status_ = r < p_ ? ArStatus::rank_limited : ArStatus::ok;
      model_.order_ = best;
      // L_n' theta = l_n, back substitution.
      for (Eigen::Index i = best - 1; i >= 0; --i) {
        Scalar s = L_(p_, i);
        for (Eigen::Index k = i + 1; k < best; ++k) s -= L_(k, i) * model_.theta_(k);
        model_.theta_(i) = s / L_(i, i);
      }
      model_.sigma2_ = std::ldexp(sse_(best - 1), 2 * exp_);
      if (opt_.compute_spectral_radius) {
        bool exact = true;
        model_.rho_ = radius_(model_.theta_.head(best), &exact);
        model_.rho_exact_ = exact;
      } else {
        model_.rho_ = Scalar(0);
        model_.rho_exact_ = false;
      }
    }
    model_.A_.row(0) = model_.theta_.transpose();
    for (Eigen::Index j = 0; j < model_.order_; ++j) model_.x0_(j) = raw(count_ - 1 - j);
  }

  SlidingArOptions<Scalar> opt_;
  Eigen::Index p_;
  Eigen::Index period_;
  Vector buf_;
  Eigen::Index head_ = 0, count_ = 0;
  Matrix G_, L_;
  Vector phi_, sse_;
  Scalar mass_ = Scalar(0);
  int exp_ = 0;
  bool has_scale_ = false;
  Eigen::Index since_ = 0;
  long long recomputations_ = 0;
  ArModel<Scalar> model_;
  CompanionSpectralRadius<Scalar> radius_;
};

}  // namespace identify
}  // namespace adastab
