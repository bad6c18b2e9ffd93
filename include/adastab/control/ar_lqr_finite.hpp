// adastab/control/ar_lqr_finite.hpp -- finite-horizon AR-LQR (thesis Sec. 3.2,
// Algorithm 3.3, Eqs. (3.21)-(3.30)).
//
// Per sampling instant t_i (Algorithm 3.3):
//  1. the disturbance samples feed the sliding AR identifier (Algorithm 3.1,
//     one channel per column of Bzd, stacked block-diagonally);
//  2. until every channel has S_min samples: the plain LQR of Eqs.
//     (3.29)-(3.30), u = -K_x(0) x (reported as IdentificationNotReady);
//  3. otherwise the first gain K(0) = [K_x(0), K_z(0)] of the receding-horizon
//     recursion (3.28) for the augmented model (3.24), with P(i_T) = 0 (local
//     time k = 0..i_T; transposes as thesis-notes item 3), applied to
//     x~ = [x; x_z]: u = -K_x(0) x - K_z(0) x_z (Eq. (3.27)).
//
// Structured path (default). In blocks, with E = Bzd C_z, F = A_z,
//    G(k) = R + Bd' P11(k+1) Bd,   K_x(k) = G(k)^-1 Bd' P11(k+1) Ad,
//    P11(k) = Q + Ad' P11(k+1) Ad - (Bd' P11(k+1) Ad)' K_x(k),   P11(i_T) = 0,
//    Acl(k) = Ad - Bd K_x(k),
//    D(k) = P11(k) E + P12(k) F,   P12(k) = Acl(k)' D(k+1),    P12(i_T) = 0,
//    K_z(k) = G(k)^-1 Bd' D(k+1).
// The plant part (P11, K_x, G, Acl) does not depend on the disturbance model
// (and the horizon is a fixed receding window), so it is computed ONCE at
// construction; K_x(0) is also the law of Eq. (3.29)-(3.30). Unrolling D:
//    D(1) = sum_{j=0}^{i_T-1} Phi_j' P11(j+1) E F^j,  Phi_0 = I,
//    Phi_j = Acl(j) Acl(j-1) ... Acl(1),
// (the j = i_T - 1 term vanishes since P11(i_T) = 0), hence
//    K_z(0) = sum_{j=0}^{i_T-2} M_j C_z F^j,
//    M_j = G(0)^-1 Bd' Phi_j' P11(j+1) Bzd   (m x n_d, precomputed).
// The M_j are formed at construction by one backward pass storing P11 at
// checkpoints every ~sqrt(i_T) steps and one forward pass that recomputes a
// segment of K_x(k) at a time (memory O(sqrt(i_T) n^2 + i_T m n_d), time
// about two plant recursions). Per update K_z(0) is evaluated by Horner's
// scheme backwards, X <- X F + M_j C_z for j = i_T-2 .. 0, channel by channel,
// using the companion structure (X F = first column times theta' plus a
// shift): O(i_T m n_z), F^j is never formed, so an unstable AR model does not
// overflow unless the true gain does.
//
// Naive path (options.path = Naive, the reference): the full augmented
// recursion (3.28) of order n + n_z over i_T steps every update
// (linalg::solve_dre). It allocates; for long horizons and unstable AR
// models P22 overflows, which is caught and reported (never NaN).
//
// Fallbacks (never NaN): identification not ready -> the plain LQR of Eq.
// (3.29); a non-finite gain or a thrown solve -> the last valid law (applied
// to the current samples) or the plain LQR when there is none yet
// (SolverFailed). Exceptions never leave update().
//
// Unstable identified models (options.max_disturbance_growth): the
// feedforward of Eq. (3.28) sums the predicted disturbance A_z^j x_z over
// the whole horizon, so an identified model with rho(A_z) > 1 (typical of
// the first half second of an earthquake) is extrapolated by up to
// rho^(i_T - 1): 1.01^4999 = 4e21 for the building of Sec. 5.2, which drives
// the structure to 1e17 m within one sample (measured). The thesis gives no
// rule. With rho(A_z)^(i_T - 1) > max_disturbance_growth the update applies
// the plain LQR of Eq. (3.29) instead (no feedforward from a model that
// cannot be trusted over the horizon), reported as NoDisturbanceModel with
// phase "identified model too unstable for the horizon: plain LQR (3.29)".
// Default +inf: the literal Algorithm 3.3.
//
// Constructor preconditions (argument names): plant.Ad/Bd/Bzd (sizes,
// finite), Q (n x n, symmetric PSD), R (m x m, SPD), options.horizon >= 1
// (i_T), options.identifier (as in ar_lqr_infinite.hpp), h > 0 for the
// continuous constructor. No stabilisability is needed (finite horizon).
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "adastab/control/adaptive_controller.hpp"
#include "adastab/control/augmented_model.hpp"
#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/identify/multi_channel.hpp"
#include "adastab/linalg/riccati.hpp"

namespace adastab {
namespace control {

template <typename Scalar>
struct ArLqrFiniteOptions {
  /// Identifier settings per channel (see ArLqrInfiniteOptions::identifier).
  std::vector<identify::SlidingArOptions<Scalar>> identifier;
  /// Receding horizon i_T (>= 1) of Eqs. (3.25)-(3.28).
  int horizon = 300;
  /// Largest admissible extrapolation rho(A_z)^(i_T - 1) of the identified
  /// disturbance model over the horizon (> 1; +inf: never limited, the
  /// literal Algorithm 3.3); above it the plain LQR (3.29) is applied.
  Scalar max_disturbance_growth = std::numeric_limits<Scalar>::infinity();
  ArLqrPath path = ArLqrPath::Structured;
};

template <typename Scalar>
class ArLqrFinite final : public AdaptiveController<Scalar> {
  using Base = AdaptiveController<Scalar>;

 public:
  using Vector = typename Base::Vector;
  using Matrix = typename Base::Matrix;
  using Input = typename Base::Input;
  using Options = ArLqrFiniteOptions<Scalar>;
  using Plant = DiscretePlant<Scalar>;

  /// Discrete plant (Eq. (3.21)).
  template <typename DQ, typename DR>
  ArLqrFinite(const Plant& plant, const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
              const Options& options = Options())
      : Base(checked(plant).states(), plant.inputs(), plant.channels(), 0),
        plant_(plant),
        opt_(options),
        ident_(detail::channel_options<Scalar>(options.identifier, plant.channels(), true)) {
    init(Matrix(Q), Matrix(R));
  }

  /// Continuous plant x' = A x + B u + Bz z, discretised once by zoh with h.
  template <typename DA, typename DB, typename DZ, typename DQ, typename DR>
  ArLqrFinite(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DZ>& Bz,
              Scalar h, const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
              const Options& options = Options())
      : ArLqrFinite(Plant::from_continuous(A, B, Bz, h), Q, R, options) {}

  const char* name() const noexcept override { return "ArLqrFinite"; }
  const Plant& plant() const noexcept { return plant_; }
  const Options& options() const noexcept { return opt_; }
  /// K_x(0) of the plant recursion: the law of Eq. (3.29)-(3.30) and the
  /// state part of every AR-LQR gain.
  const Matrix& plant_gain() const noexcept { return Kx0_; }
  /// The precomputed M_j, j = 0..i_T-2, as an m x (n_d (i_T - 1)) matrix
  /// (columns j n_d .. j n_d + n_d - 1).
  const Matrix& feedforward_terms() const noexcept { return M_; }
  const identify::MultiChannelArIdentifier<Scalar>& identifier() const noexcept { return ident_; }

 protected:
  void compute_control(const Input& in, Eigen::Ref<Vector> u) override {
    auto& d = this->mutable_diagnostics();
    try {
      history_.push(in.disturbance);
      const bool ready = ident_.update(in.disturbance);
      if (!ready) {
        apply_plant(in, u, FallbackReason::IdentificationNotReady, "identifying: plain LQR (3.29)");
        return;
      }
      nz_ = ident_.order();
      d.ar_order = static_cast<int>(nz_);
      Eigen::Index off = 0;
      for (Eigen::Index j = 0; j < ident_.channels(); ++j) {
        const auto& mdl = ident_.channel(j).model();
        d.ar_coefficients.segment(off, mdl.order()) = mdl.theta();
        off += mdl.order();
      }
      d.spectral_radius = ident_.spectral_radius();
      if (std::isfinite(static_cast<double>(opt_.max_disturbance_growth)) && opt_.horizon > 1) {
        using std::log;
        const Scalar rho = d.spectral_radius;
        // rho^(i_T - 1) > bound, in logarithms (no overflow).
        if (!(rho <= Scalar(1)) &&
            !(Scalar(opt_.horizon - 1) * log(rho) <= log(opt_.max_disturbance_growth))) {
          apply_plant(in, u, FallbackReason::NoDisturbanceModel,
                      "identified model too unstable for the horizon: plain LQR (3.29)");
          return;
        }
      }
      bool ok;
      if (opt_.path == ArLqrPath::Naive)
        ok = naive_gain();
      else
        ok = structured_gain();
      if (!ok || !Kz_.leftCols(nz_).allFinite() || !current_Kx().allFinite()) {
        apply_last(in, u, "gain not finite or solve failed: last valid law");
        return;
      }
      u.noalias() = -current_Kx() * in.state;
      u.noalias() -= Kz_.leftCols(nz_) * ident_.x_z0();
      last_Kx_ = current_Kx();
      last_Kz_.leftCols(nz_) = Kz_.leftCols(nz_);
      for (Eigen::Index j = 0; j < ident_.channels(); ++j)
        last_orders_[static_cast<std::size_t>(j)] = ident_.channel(j).model().order();
      last_nz_ = nz_;
      has_last_ = true;
      d.alpha = Scalar(1);
      d.state_gain = current_Kx();
      d.disturbance_gain.setZero();
      d.disturbance_gain.leftCols(nz_) = Kz_.leftCols(nz_);
      d.phase = "AR-LQR (finite horizon)";
    } catch (const std::exception&) {
      apply_last(in, u, "exception in update: last valid law");
    } catch (...) {
      apply_last(in, u, "exception in update: last valid law");
    }
  }

  void fallback_control(const Input& in, Eigen::Ref<Vector> u) override { u.noalias() = -Kx0_ * in.state; }

  void do_reset() override {
    ident_ = identify::MultiChannelArIdentifier<Scalar>(chan_opts_);  // no reset() in its API
    history_.clear();
    has_last_ = false;
    nz_ = 0;
    auto& d = this->mutable_diagnostics();
    d.ar_order = 0;
    d.ar_coefficients.setZero();
    d.spectral_radius = Scalar(0);
    d.alpha = Scalar(1);
    d.state_gain = Kx0_;
    d.disturbance_gain.setZero();
    d.phase = "";
  }

 private:
  static const Plant& checked(const Plant& p) {
    validate_plant(p);
    return p;
  }

  const Matrix& current_Kx() const { return use_naive_Kx_ ? naive_Kx_ : Kx0_; }

  void init(const Matrix& Q, const Matrix& R) {
    const Eigen::Index n = plant_.states(), m = plant_.inputs(), nd = plant_.channels();
    require_size("Q", Q, n, n);
    require_size("R", R, m, m);
    require_finite("Q", Q);
    require_finite("R", R);
    require_positive_semidefinite("Q", Q);
    require_positive_definite("R", R);
    if (opt_.horizon < 1) throw InvalidArgument("options.horizon", "(i_T) must be >= 1");
    if (!(opt_.max_disturbance_growth > Scalar(1)))
      throw InvalidArgument("options.max_disturbance_growth", "must be > 1 (+inf: no limit)");
    Q_ = (Q + Q.transpose()) / Scalar(2);
    R_ = (R + R.transpose()) / Scalar(2);
    chan_opts_ = detail::channel_options<Scalar>(opt_.identifier, nd, true);
    Eigen::Index nz_max = 0, nmax_max = 0;
    for (const auto& o : chan_opts_) {
      nz_max += o.n_max;
      nmax_max = std::max(nmax_max, o.n_max);
    }
    history_ = detail::ArDisturbanceHistory<Scalar>(nd, nmax_max);
    precompute();
    X_ = Matrix::Zero(m, nmax_max);
    t_ = Vector::Zero(m);
    Kz_ = Matrix::Zero(m, nz_max);
    last_Kz_ = Matrix::Zero(m, nz_max);
    last_Kx_ = Kx0_;
    last_orders_.assign(static_cast<std::size_t>(nd), 0);
    auto& d = this->mutable_diagnostics();
    d.ar_coefficients = Vector::Zero(nz_max);
    d.disturbance_gain = Matrix::Zero(m, nz_max);
    d.state_gain = Kx0_;
    d.alpha = Scalar(1);
  }

  /// One step of the plant recursion: from P = P11(k+1) the gain K = K_x(k),
  /// G(k) = L L' (in llt) and P11(k) into Pn.
  struct PlantStep {
    Matrix PA, PB, S, Y;
    Eigen::LLT<Matrix> llt;
    void operator()(const Matrix& A, const Matrix& B, const Matrix& Q, const Matrix& R, const Matrix& P, Matrix& K,
                    Matrix& Pn) {
      PA.noalias() = P * A;
      PB.noalias() = P * B;
      S = R;
      S.noalias() += B.transpose() * PB;
      llt.compute(S);
      if (llt.info() != Eigen::Success)
        throw NumericalError("ArLqrFinite: R + B'P11(k+1)B not numerically positive definite");
      Y.noalias() = PB.transpose() * A;  // B'PA
      K = llt.solve(Y);
      Pn = Q;
      Pn.noalias() += A.transpose() * PA;
      Pn.noalias() -= Y.transpose() * K;
      Pn = (Pn + Pn.transpose()).eval() / Scalar(2);
      if (!Pn.allFinite()) throw NumericalError("ArLqrFinite: plant Riccati recursion overflowed");
    }
  };

  void precompute() {
    using std::ceil;
    using std::sqrt;
    const Matrix& A = plant_.Ad;
    const Matrix& B = plant_.Bd;
    const Eigen::Index n = A.rows(), m = B.cols(), nd = plant_.channels();
    const Eigen::Index T = opt_.horizon;
    const Eigen::Index c = std::max<Eigen::Index>(1, static_cast<Eigen::Index>(ceil(sqrt(double(T)))));
    PlantStep step;
    // Pass 1: P11(T) = 0 back to P11(0); checkpoints P11(s c), s c < T.
    std::vector<Matrix> cp(static_cast<std::size_t>((T - 1) / c + 1));
    Matrix P = Matrix::Zero(n, n), Pn, K;
    Eigen::LLT<Matrix> llt0;
    for (Eigen::Index k = T - 1; k >= 0; --k) {
      step(A, B, Q_, R_, P, K, Pn);
      if (k == 0) {
        Kx0_ = K;
        llt0 = step.llt;
      }
      P.swap(Pn);
      if (k % c == 0) cp[static_cast<std::size_t>(k / c)] = P;
    }
    // Pass 2: M_j = V_j' P11(j+1) Bzd with V_0 = Bd G(0)^-1, V_j = Acl(j) V_{j-1}.
    M_ = Matrix::Zero(m, nd * std::max<Eigen::Index>(T - 1, 0));
    if (T < 2) return;
    Matrix V = llt0.solve(B.transpose()).transpose();  // B G0^-1 (G0 symmetric)
    std::vector<Matrix> segK(static_cast<std::size_t>(c)), segPBz(static_cast<std::size_t>(c));
    Matrix KV, AV;
    for (Eigen::Index lo = 0; lo <= T - 2; lo += c) {
      const Eigen::Index hi = std::min(lo + c - 1, T - 2);
      const Eigen::Index top = std::min(lo + c, T);
      P = top == T ? Matrix::Zero(n, n) : cp[static_cast<std::size_t>(top / c)];
      for (Eigen::Index k = top - 1; k >= lo; --k) {
        if (k <= hi) segPBz[static_cast<std::size_t>(k - lo)].noalias() = P * plant_.Bzd;  // P11(k+1) Bzd
        step(A, B, Q_, R_, P, K, Pn);
        if (k <= hi) segK[static_cast<std::size_t>(k - lo)] = K;
        P.swap(Pn);
      }
      for (Eigen::Index j = lo; j <= hi; ++j) {
        if (j > 0) {
          const Matrix& Kj = segK[static_cast<std::size_t>(j - lo)];
          KV.noalias() = Kj * V;
          AV.noalias() = A * V;
          AV.noalias() -= B * KV;
          V.swap(AV);
        }
        M_.middleCols(j * nd, nd).noalias() = V.transpose() * segPBz[static_cast<std::size_t>(j - lo)];
      }
    }
  }

  /// K_z(0) by Horner's scheme (see header), channel by channel.
  bool structured_gain() {
    use_naive_Kx_ = false;
    const Eigen::Index m = plant_.inputs(), nd = plant_.channels();
    const Eigen::Index T = opt_.horizon;
    Eigen::Index off = 0;
    for (Eigen::Index ch = 0; ch < ident_.channels(); ++ch) {
      const auto& mdl = ident_.channel(ch).model();
      const Eigen::Index nj = mdl.order();
      const Scalar* th = mdl.theta().data();
      Scalar* X = X_.data();
      std::fill(X, X + m * nj, Scalar(0));
      const Scalar* Mb = M_.data();
      if (m == 1) {
        for (Eigen::Index j = T - 2; j >= 0; --j) {
          const Scalar t = X[0];
          for (Eigen::Index c = 0; c + 1 < nj; ++c) X[c] = t * th[c] + X[c + 1];
          X[nj - 1] = t * th[nj - 1];
          X[0] += Mb[j * nd + ch];
        }
      } else {
        Scalar* t = t_.data();
        for (Eigen::Index j = T - 2; j >= 0; --j) {
          const Scalar* mj = Mb + (j * nd + ch) * m;
          for (Eigen::Index r = 0; r < m; ++r) t[r] = X[r];
          for (Eigen::Index c = 0; c + 1 < nj; ++c) {
            const Scalar tc = th[c];
            Scalar* xc = X + c * m;
            const Scalar* xn = X + (c + 1) * m;
            for (Eigen::Index r = 0; r < m; ++r) xc[r] = t[r] * tc + xn[r];
          }
          const Scalar tl = th[nj - 1];
          Scalar* xl = X + (nj - 1) * m;
          for (Eigen::Index r = 0; r < m; ++r) xl[r] = t[r] * tl;
          for (Eigen::Index r = 0; r < m; ++r) X[r] += mj[r];
        }
      }
      Kz_.middleCols(off, nj) = X_.leftCols(nj);
      off += nj;
    }
    return true;
  }

  /// The naive reference: the augmented recursion (3.28) over i_T steps.
  bool naive_gain() {
    try {
      const auto aug = augment(plant_, ident_.A_z(), ident_.C_z(), Q_);
      const Matrix Pt = Matrix::Zero(aug.A.rows(), aug.A.rows());
      const auto res = linalg::solve_dre(aug.A, aug.B, aug.Q, R_, opt_.horizon, Pt);
      const Eigen::Index n = plant_.states();
      naive_Kx_ = res.K[0].leftCols(n);
      Kz_.leftCols(nz_) = res.K[0].rightCols(nz_);
      use_naive_Kx_ = true;
      return naive_Kx_.allFinite();
    } catch (const std::exception&) {
      return false;
    }
  }

  void apply_plant(const Input& in, Eigen::Ref<Vector> u, FallbackReason why, const char* phase) {
    auto& d = this->mutable_diagnostics();
    u.noalias() = -Kx0_ * in.state;
    this->set_fallback(why);
    d.alpha = Scalar(1);
    d.state_gain = Kx0_;
    d.disturbance_gain.setZero();
    d.phase = phase;
    if (why == FallbackReason::IdentificationNotReady) {
      d.ar_order = 0;
      d.spectral_radius = Scalar(0);
    }
  }

  void apply_last(const Input& in, Eigen::Ref<Vector> u, const char* phase) {
    if (!has_last_) {
      apply_plant(in, u, FallbackReason::SolverFailed, phase);
      return;
    }
    auto& d = this->mutable_diagnostics();
    u.noalias() = -last_Kx_ * in.state;
    Eigen::Index off = 0;
    for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(last_orders_.size()); ++j) {
      const Eigen::Index nj = last_orders_[static_cast<std::size_t>(j)];
      u.noalias() -= last_Kz_.middleCols(off, nj) * history_.channel(j, nj);
      off += nj;
    }
    this->set_fallback(FallbackReason::SolverFailed);
    d.alpha = Scalar(1);
    d.state_gain = last_Kx_;
    d.disturbance_gain.setZero();
    d.disturbance_gain.leftCols(last_nz_) = last_Kz_.leftCols(last_nz_);
    d.phase = phase;
  }

  Plant plant_;
  Options opt_;
  identify::MultiChannelArIdentifier<Scalar> ident_;
  std::vector<identify::SlidingArOptions<Scalar>> chan_opts_;
  Matrix Q_, R_;
  Matrix Kx0_;       ///< K_x(0), m x n
  Matrix M_;         ///< M_j, m x n_d (i_T - 1)
  Matrix X_;         ///< Horner workspace, m x n_max
  Vector t_;         ///< Horner workspace, m
  Matrix Kz_;        ///< K_z(0), m x n_z capacity
  Matrix naive_Kx_;
  bool use_naive_Kx_ = false;
  Eigen::Index nz_ = 0;
  bool has_last_ = false;
  Matrix last_Kx_, last_Kz_;
  std::vector<Eigen::Index> last_orders_;
  Eigen::Index last_nz_ = 0;
  detail::ArDisturbanceHistory<Scalar> history_;
};

}  // namespace control
}  // namespace adastab
