#pragma once
// Bodies of ArLqrFinite (Alg. 3.3, structured and naive paths); double: src/control/ar_lqr_finite.cpp.

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <vector>

#include "adastab/control/ar_lqr_finite.hpp"
#include "adastab/linalg/checks.hpp"

namespace adastab {
namespace control {

template <typename Scalar>
const char* ArLqrFinite<Scalar>::name() const noexcept { return "ArLqrFinite"; }

template <typename Scalar>
void ArLqrFinite<Scalar>::compute_control(const Input& in, Eigen::Ref<Vector> u) {
  auto& d = this->mutable_diagnostics();
  try {
    history_.push(in.disturbance);
    const bool ready = ident_.update(in.disturbance);
    if (gap_wait_ > 0) {
      // The window still holds samples from before a disturbance gap.
      --gap_wait_;
      apply_plant(in, u, FallbackReason::IdentificationNotReady,
                  "disturbance gap in the window: plain LQR (3.29)");
      return;
    }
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
      d.channel_orders(j) = static_cast<int>(mdl.order());
      off += mdl.order();
    }
    d.disturbance_model_radius = ident_.spectral_radius();
    if (std::isfinite(static_cast<double>(opt_.max_disturbance_growth)) && opt_.horizon > 1) {
      using std::log;
      const Scalar rho = d.disturbance_model_radius;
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
    d.closed_loop_radius = rho_cl0_;  // K_x(0) of both paths (the naive one equals it)
    d.disturbance_gain.setZero();
    d.disturbance_gain.leftCols(nz_) = Kz_.leftCols(nz_);
    d.phase = "AR-LQR (finite horizon)";
  } catch (const std::exception&) {
    apply_last(in, u, "exception in update: last valid law");
  } catch (...) {
    apply_last(in, u, "exception in update: last valid law");
  }
}

template <typename Scalar>
void ArLqrFinite<Scalar>::fallback_control(const Input& in, Eigen::Ref<Vector> u) { u.noalias() = -Kx0_ * in.state; }

template <typename Scalar>
void ArLqrFinite<Scalar>::state_feedback_fallback(const Input& in, Eigen::Ref<Vector> u) {
  // The sample is not fed to the identifier; the window, which already holds
  // samples from before the gap, must be refilled before a model is used.
  gap_wait_ = gap_span_;
  history_.clear();
  has_last_ = false;
  nz_ = 0;
  auto& d = this->mutable_diagnostics();
  d.ar_order = 0;
  d.disturbance_model_radius = Scalar(0);
  apply_plant(in, u, FallbackReason::NonFiniteDisturbance, "disturbance sample not finite: plain LQR (3.29)");
}

template <typename Scalar>
void ArLqrFinite<Scalar>::do_reset() {
  ident_ = identify::MultiChannelArIdentifier<Scalar>(chan_opts_);  // no reset() in its API
  history_.clear();
  has_last_ = false;
  nz_ = 0;
  gap_wait_ = 0;
  auto& d = this->mutable_diagnostics();
  d.ar_order = 0;
  d.ar_coefficients.setZero();
  d.disturbance_model_radius = Scalar(0);
  d.closed_loop_radius = rho_cl0_;
  d.alpha = Scalar(1);
  d.state_gain = Kx0_;
  d.disturbance_gain.setZero();
  d.phase = "";
}

template <typename Scalar>
auto ArLqrFinite<Scalar>::checked(const Plant& p) -> const Plant& {
  validate_plant(p);
  return p;
}

template <typename Scalar>
void ArLqrFinite<Scalar>::init(const Matrix& Q, const Matrix& R) {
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
  gap_span_ = 0;
  for (const auto& o : chan_opts_) gap_span_ = std::max(gap_span_, o.capacity + o.n_max);
  gap_wait_ = 0;
  precompute();
  {
    Matrix Acl = plant_.Ad;
    Acl.noalias() -= plant_.Bd * Kx0_;
    rho_cl0_ = linalg::spectral_radius(Acl);
  }
  X_ = Matrix::Zero(m, nmax_max);
  t_ = Vector::Zero(m);
  Kz_ = Matrix::Zero(m, nz_max);
  last_Kz_ = Matrix::Zero(m, nz_max);
  last_Kx_ = Kx0_;
  last_orders_.assign(static_cast<std::size_t>(nd), 0);
  auto& d = this->mutable_diagnostics();
  d.ar_coefficients = Vector::Zero(nz_max);
  d.channel_orders = Eigen::Matrix<int, Eigen::Dynamic, 1>::Zero(nd);
  d.disturbance_gain = Matrix::Zero(m, nz_max);
  d.state_gain = Kx0_;
  d.alpha = Scalar(1);
  d.closed_loop_radius = rho_cl0_;
}

template <typename Scalar>
void ArLqrFinite<Scalar>::PlantStep::operator()(const Matrix& A, const Matrix& B, const Matrix& Q, const Matrix& R,
                                                const Matrix& P, Matrix& K, Matrix& Pn) {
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

template <typename Scalar>
void ArLqrFinite<Scalar>::precompute() {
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

template <typename Scalar>
bool ArLqrFinite<Scalar>::structured_gain() {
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

template <typename Scalar>
bool ArLqrFinite<Scalar>::naive_gain() {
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

template <typename Scalar>
void ArLqrFinite<Scalar>::apply_plant(const Input& in, Eigen::Ref<Vector> u, FallbackReason why, const char* phase) {
  auto& d = this->mutable_diagnostics();
  u.noalias() = -Kx0_ * in.state;
  this->set_fallback(why);
  d.alpha = Scalar(1);
  d.state_gain = Kx0_;
  d.closed_loop_radius = rho_cl0_;
  d.disturbance_gain.setZero();
  d.phase = phase;
  if (why == FallbackReason::IdentificationNotReady) {
    d.ar_order = 0;
    d.disturbance_model_radius = Scalar(0);
  }
}

template <typename Scalar>
void ArLqrFinite<Scalar>::apply_last(const Input& in, Eigen::Ref<Vector> u, const char* phase) {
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
  d.closed_loop_radius = rho_cl0_;
  d.disturbance_gain.setZero();
  d.disturbance_gain.leftCols(last_nz_) = last_Kz_.leftCols(last_nz_);
  d.phase = phase;
}

}  // namespace control
}  // namespace adastab
