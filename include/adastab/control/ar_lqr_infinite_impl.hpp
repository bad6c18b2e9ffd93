#pragma once
// Bodies of ArLqrInfinite (Alg. 3.4, structured and naive paths); double: src/control/ar_lqr_infinite.cpp.

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "adastab/control/ar_lqr_infinite.hpp"
#include "adastab/linalg/checks.hpp"

namespace adastab {
namespace control {

namespace detail {

/// Solves the k x k (k <= 4) system M y = b in place by Gaussian elimination
/// with partial pivoting; false if a pivot is zero or not finite.
template <typename Scalar>
bool solve_small_system(Scalar (&M)[4][4], Scalar (&b)[4], int k) {
  using std::abs;
  for (int c = 0; c < k; ++c) {
    int p = c;
    Scalar best = abs(M[c][c]);
    for (int r = c + 1; r < k; ++r)
      if (abs(M[r][c]) > best) {
        best = abs(M[r][c]);
        p = r;
      }
    if (!(best > Scalar(0)) || !std::isfinite(static_cast<double>(best))) return false;
    if (p != c) {
      for (int j = 0; j < k; ++j) std::swap(M[c][j], M[p][j]);
      std::swap(b[c], b[p]);
    }
    for (int r = c + 1; r < k; ++r) {
      const Scalar f = M[r][c] / M[c][c];
      for (int j = c + 1; j < k; ++j) M[r][j] -= f * M[c][j];
      b[r] -= f * b[c];
    }
  }
  for (int r = k - 1; r >= 0; --r) {
    Scalar s = b[r];
    for (int j = r + 1; j < k; ++j) s -= M[r][j] * b[j];
    b[r] = s / M[r][r];
  }
  return true;
}

/// Spectral radius from a real Schur factor T (top-left n x n of a buffer).
template <typename Derived>
typename Derived::Scalar schur_spectral_radius(const Eigen::MatrixBase<Derived>& T, Eigen::Index n) {
  using Scalar = typename Derived::Scalar;
  using std::abs;
  using std::sqrt;
  Scalar rho(0);
  for (Eigen::Index i = 0; i < n;) {
    if (i == n - 1 || T(i + 1, i) == Scalar(0)) {
      rho = std::max(rho, abs(T(i, i)));
      ++i;
    } else {
      const Scalar a = T(i, i), b = T(i, i + 1), c = T(i + 1, i), d = T(i + 1, i + 1);
      const Scalar p = (a - d) / Scalar(2), disc = p * p + b * c;
      if (disc < Scalar(0)) {
        const Scalar re = (a + d) / Scalar(2);
        rho = std::max(rho, sqrt(re * re - disc));  // |re + i sqrt(-disc)|, re^2 + (-disc)
      } else {
        const Scalar s = sqrt(disc), mid = (a + d) / Scalar(2);
        rho = std::max(rho, std::max(abs(mid + s), abs(mid - s)));
      }
      i += 2;
    }
  }
  return rho;
}

}  // namespace detail

template <typename Scalar>
const char* ArLqrInfinite<Scalar>::name() const noexcept { return "ArLqrInfinite"; }

template <typename Scalar>
auto ArLqrInfinite<Scalar>::alpha_grid() const -> std::vector<Scalar> {
  std::vector<Scalar> g;
  for (Eigen::Index k = 0; k < grid_size_; ++k) g.push_back(entries_[static_cast<std::size_t>(k)].alpha);
  return g;
}

template <typename Scalar>
auto ArLqrInfinite<Scalar>::grid_closed_loop_radii() const -> std::vector<Scalar> {
  std::vector<Scalar> g;
  for (Eigen::Index k = 0; k < grid_size_; ++k)
    g.push_back(entries_[static_cast<std::size_t>(k)].closed_loop_radius);
  return g;
}

template <typename Scalar>
void ArLqrInfinite<Scalar>::compute_control(const Input& in, Eigen::Ref<Vector> u) {
  auto& d = this->mutable_diagnostics();
  try {
    history_.push(in.disturbance);
    const bool ready = ident_.update(in.disturbance);
    if (gap_wait_ > 0) {
      // The window still holds samples from before a disturbance gap: a fit
      // would treat them as adjacent to the ones after it.
      --gap_wait_;
      apply_plant(in, u, FallbackReason::IdentificationNotReady,
                  "disturbance gap in the window: plant LQR (3.29)");
      return;
    }
    if (!ready) {
      apply_plant(in, u, FallbackReason::IdentificationNotReady, "identifying: plant LQR");
      return;
    }
    nz_ = ident_.order();
    fill_model_diagnostics(d);
    if (!factor_models()) {
      apply_last(in, u, "Schur iteration of A_z failed: last valid law");
      return;
    }
    d.disturbance_model_radius = rho_used_;
    Scalar alpha = Scalar(1);
    if (!(rho_used_ < opt_.beta)) alpha = opt_.beta / rho_used_;
    Eigen::Index k = 0;
    if (!select_alpha(alpha, k)) {
      apply_last(in, u, "alpha below alpha_min: last valid law", FallbackReason::AlphaBelowMinimum);
      return;
    }
    const bool exact = opt_.alpha_policy == AlphaPolicy::Exact && k == exact_slot_;
    bool raised = false;
    bool ok = false;
    if (opt_.path == ArLqrPath::Naive) {
      if (!exact && raise_[static_cast<std::size_t>(k)] != k) {
        k = raise_[static_cast<std::size_t>(k)];
        raised = true;
      }
      // Same alpha as the structured path: the grid point (Cached) or exact.
      ok = naive_gain(exact ? alpha : entries_[static_cast<std::size_t>(k)].alpha);
      if (ok && exact && !(rho_cl_ < Scalar(1))) {
        k = stabilising_above(alpha);
        raised = true;
        ok = naive_gain(entries_[static_cast<std::size_t>(k)].alpha);
      }
      if (ok && !(rho_cl_ < Scalar(1))) ok = false;  // never apply a destabilising K_x
    } else {
      if (exact) {
        if (!ensure_exact_entry(alpha)) {
          apply_last(in, u, "DARE for alpha failed: last valid law");
          return;
        }
        if (!entries_[static_cast<std::size_t>(exact_slot_)].stabilising) {
          k = stabilising_above(alpha);
          raised = true;
        }
      } else if (raise_[static_cast<std::size_t>(k)] != k) {
        k = raise_[static_cast<std::size_t>(k)];
        raised = true;
      }
      const Entry& e = entries_[static_cast<std::size_t>(k)];
      if (!e.valid) {
        apply_last(in, u, "DARE for grid alpha failed at construction: last valid law");
        return;
      }
      ok = structured_gain(e);
      if (ok) {
        kx_src_ = static_cast<int>(k);
        rho_cl_ = e.closed_loop_radius;
      }
      alpha_ = e.alpha;
    }
    if (!ok || !Kz_.leftCols(nz_).allFinite()) {
      apply_last(in, u, "gain computation failed: last valid law");
      return;
    }
    // u = -K_x x - K_z x_z, Eq. (3.47).
    u.noalias() = -(current_Kx()) * in.state;
    u.noalias() -= Kz_.leftCols(nz_) * ident_.x_z0();
    // Remember the law.
    last_Kx_ = current_Kx();
    last_Kz_.leftCols(nz_) = Kz_.leftCols(nz_);
    for (Eigen::Index j = 0; j < ident_.channels(); ++j)
      last_orders_[static_cast<std::size_t>(j)] = ident_.channel(j).model().order();
    last_alpha_ = alpha_;
    last_rho_cl_ = rho_cl_;
    last_nz_ = nz_;
    has_last_ = true;
    d.alpha = alpha_;
    d.closed_loop_radius = rho_cl_;
    d.state_gain = current_Kx();
    d.disturbance_gain.setZero();
    d.disturbance_gain.leftCols(nz_) = Kz_.leftCols(nz_);
    if (raised) {
      this->set_fallback(FallbackReason::DestabilisingGain);
      d.phase = "AR-LQR (alpha raised: the gain of the required alpha destabilises the plant)";
    } else {
      d.phase = alpha_ < Scalar(1) ? "AR-LQR (alpha-shifted)" : "AR-LQR";
    }
  } catch (const std::exception&) {
    apply_last(in, u, "exception in update: last valid law");
  } catch (...) {
    apply_last(in, u, "exception in update: last valid law");
  }
}

template <typename Scalar>
void ArLqrInfinite<Scalar>::state_feedback_fallback(const Input& in, Eigen::Ref<Vector> u) {
  // The sample is not fed to the identifier; the window, which already holds
  // samples from before the gap, must be refilled before a model is used.
  gap_wait_ = gap_span_;
  history_.clear();
  has_last_ = false;
  nz_ = 0;
  auto& d = this->mutable_diagnostics();
  d.ar_order = 0;
  d.disturbance_model_radius = Scalar(0);
  apply_plant(in, u, FallbackReason::NonFiniteDisturbance, "disturbance sample not finite: plant LQR (3.29)");
}

template <typename Scalar>
void ArLqrInfinite<Scalar>::fallback_control(const Input& in, Eigen::Ref<Vector> u) {
  u.noalias() = -entries_[0].Kx * in.state;
}

template <typename Scalar>
void ArLqrInfinite<Scalar>::do_reset() {
  ident_ = identify::MultiChannelArIdentifier<Scalar>(chan_opts_);  // no reset() in its API
  history_.clear();
  has_last_ = false;
  nz_ = 0;
  gap_wait_ = 0;
  rho_used_ = Scalar(0);
  alpha_ = Scalar(1);
  rho_cl_ = entries_[0].closed_loop_radius;
  auto& d = this->mutable_diagnostics();
  d.ar_order = 0;
  d.ar_coefficients.setZero();
  d.disturbance_model_radius = Scalar(0);
  d.closed_loop_radius = entries_[0].closed_loop_radius;
  d.alpha = Scalar(1);
  d.state_gain = entries_[0].Kx;
  d.disturbance_gain.setZero();
  d.phase = "";
}

template <typename Scalar>
auto ArLqrInfinite<Scalar>::checked(const Plant& p) -> const Plant& {
  validate_plant(p);
  return p;
}

template <typename Scalar>
auto ArLqrInfinite<Scalar>::init_identifier(const Plant& plant, const Options& o)
    -> identify::MultiChannelArIdentifier<Scalar> {
  return identify::MultiChannelArIdentifier<Scalar>(
      detail::channel_options<Scalar>(o.identifier, plant.channels(), false));
}

template <typename Scalar>
void ArLqrInfinite<Scalar>::init(const Matrix& Q, const Matrix& R) {
  const Eigen::Index n = plant_.states(), m = plant_.inputs(), nd = plant_.channels();
  require_size("Q", Q, n, n);
  require_size("R", R, m, m);
  require_finite("Q", Q);
  require_finite("R", R);
  require_positive_semidefinite("Q", Q);
  require_positive_definite("R", R);
  if (!(opt_.beta > Scalar(0) && opt_.beta < Scalar(1)))
    throw InvalidArgument("options.beta", "must be in (0, 1)");
  if (!(opt_.alpha_grid_growth > Scalar(1) && std::isfinite(static_cast<double>(opt_.alpha_grid_growth))))
    throw InvalidArgument("options.alpha_grid_growth", "must be finite and > 1");
  if (!(opt_.alpha_min > Scalar(0) && opt_.alpha_min <= Scalar(1)))
    throw InvalidArgument("options.alpha_min", "must be in (0, 1]");
  if (opt_.riccati.N.size() != 0)
    throw InvalidArgument("options.riccati.N", "must be empty: the cost of Eq. (3.46) has no cross term");
  if (opt_.update_riccati.N.size() != 0)
    throw InvalidArgument("options.update_riccati.N",
                          "must be empty: the cost of Eq. (3.46) has no cross term (an n x m N does not fit the "
                          "augmented DARE either)");
  Q_ = Q;
  R_ = R;
  chan_opts_ = detail::channel_options<Scalar>(opt_.identifier, nd, false);
  nmax_.clear();
  Eigen::Index nz_max = 0, nmax_max = 0;
  for (const auto& o : chan_opts_) {
    nmax_.push_back(o.n_max);
    nz_max += o.n_max;
    nmax_max = std::max(nmax_max, o.n_max);
  }
  nz_max_ = nz_max;
  history_ = detail::ArDisturbanceHistory<Scalar>(nd, nmax_max);
  gap_span_ = 0;
  for (const auto& o : chan_opts_) gap_span_ = std::max(gap_span_, o.capacity + o.n_max);
  gap_wait_ = 0;

  // Alpha entries: the plant LQR (alpha = 1) and, Cached, the grid.
  // Both policies: Exact falls back onto the grid when its gain destabilises.
  std::vector<Scalar> alphas{Scalar(1)};
  {
    Scalar gap = Scalar(1) - opt_.beta;  // 1 - alpha_k, from (1 - beta) r^-k0 ~ (1 - beta) / 10
    grid_k0_ = 0;
    while (gap > (Scalar(1) - opt_.beta) / Scalar(10) && grid_k0_ < 1000) {
      gap /= opt_.alpha_grid_growth;
      ++grid_k0_;
    }
    while (Scalar(1) - gap >= opt_.alpha_min) {
      if (static_cast<int>(alphas.size()) > max_alpha_grid_size)
        throw InvalidArgument("options.alpha_grid_growth",
                              "gives more than " + std::to_string(max_alpha_grid_size) +
                                  " alpha grid points (ArLqrInfinite::max_alpha_grid_size, each a DARE at "
                                  "construction); increase it or alpha_min");
      alphas.push_back(Scalar(1) - gap);
      gap *= opt_.alpha_grid_growth;
    }
  }
  grid_size_ = static_cast<Eigen::Index>(alphas.size());
  entries_.clear();
  entries_.reserve(alphas.size() + 1);
  for (std::size_t k = 0; k < alphas.size(); ++k) {
    if (k == 0) {
      entries_.push_back(make_entry(Scalar(1), opt_.riccati));  // must succeed: throws
    } else {
      try {
        entries_.push_back(make_entry(alphas[k], opt_.riccati));
      } catch (const std::exception&) {
        Entry bad;
        bad.alpha = alphas[k];
        bad.valid = false;
        entries_.push_back(std::move(bad));
      }
    }
  }
  exact_slot_ = grid_size_;
  if (opt_.alpha_policy == AlphaPolicy::Exact) entries_.push_back(entries_[0]);  // exact slot (last)
  // The plant LQR (alpha = 1) is the stabilising solution of the plant DARE.
  if (!entries_[0].stabilising)
    throw NumericalError("ArLqrInfinite: the plant LQR gain does not stabilise (Ad, Bd) (rho(Ad - Bd K) >= 1)");
  raise_.assign(static_cast<std::size_t>(grid_size_), 0);
  Eigen::Index good = 0;
  for (Eigen::Index k = 1; k < grid_size_; ++k) {
    const Entry& e = entries_[static_cast<std::size_t>(k)];
    if (!e.valid || e.stabilising) raise_[static_cast<std::size_t>(k)] = k;
    else raise_[static_cast<std::size_t>(k)] = good;
    if (e.valid && e.stabilising) good = k;
  }

  // Workspaces, all for the largest orders.
  Yh_ = Matrix::Zero(n, nz_max);
  Eh_ = Matrix::Zero(n, nz_max);
  LE_ = Matrix::Zero(m, nmax_max);
  Kz_ = Matrix::Zero(m, nz_max);
  last_Kz_ = Matrix::Zero(m, nz_max);
  last_Kx_ = entries_[0].Kx;
  last_orders_.assign(static_cast<std::size_t>(nd), 0);
  S_.clear();
  V_.clear();
  for (Eigen::Index j = 0; j < nd; ++j) {
    S_.push_back(Matrix::Zero(nmax_[static_cast<std::size_t>(j)], nmax_[static_cast<std::size_t>(j)]));
    V_.push_back(Matrix::Zero(nmax_[static_cast<std::size_t>(j)], nmax_[static_cast<std::size_t>(j)]));
  }
  schur_.clear();
  companion_.clear();
  eye_.clear();
  schur_.reserve(static_cast<std::size_t>(nmax_max));
  for (Eigen::Index k = 1; k <= nmax_max; ++k) {
    companion_.push_back(Matrix::Zero(k, k));
    if (k > 1) companion_.back().bottomLeftCorner(k - 1, k - 1).setIdentity();
    eye_.push_back(Matrix::Identity(k, k));
    // A sized but never computed RealSchur has an indeterminate
    // ComputationInfo, and relocating or copying it reads that value
    // (undefined behaviour, UBSan): one decomposition of the theta = 0
    // companion matrix defines every member (as identify/companion does).
    schur_.emplace_back(k);
    schur_.back().computeFromHessenberg(companion_.back(), companion_.back(), false);
  }

  auto& d = this->mutable_diagnostics();
  d.ar_coefficients = Vector::Zero(nz_max);
  d.channel_orders = Eigen::Matrix<int, Eigen::Dynamic, 1>::Zero(nd);
  d.disturbance_gain = Matrix::Zero(m, nz_max);
  d.state_gain = entries_[0].Kx;
  d.alpha = Scalar(1);
  d.closed_loop_radius = entries_[0].closed_loop_radius;
  rho_cl_ = entries_[0].closed_loop_radius;
  last_rho_cl_ = rho_cl_;
  kx_src_ = 0;
}

template <typename Scalar>
auto ArLqrInfinite<Scalar>::make_entry(Scalar alpha, const linalg::RiccatiOptions<Scalar>& ropt) const -> Entry {
  const Matrix& A = plant_.Ad;
  const Matrix& B = plant_.Bd;
  linalg::RiccatiOptions<Scalar> o = ropt;
  o.alpha = alpha;
  auto res = linalg::solve_dare(A, B, Q_, R_, o);
  Entry e;
  e.alpha = alpha;
  const Scalar a2 = alpha * alpha;
  e.Kx = res.K;  // alpha^2 G^-1 B' P11 A (gain of the shifted problem, Eq. (3.46))
  Matrix G = R_;
  G.noalias() += a2 * (B.transpose() * res.P * B);
  G = (G + G.transpose()).eval() / Scalar(2);
  Eigen::LLT<Matrix> llt(G);
  if (llt.info() != Eigen::Success) throw NumericalError("ArLqrInfinite: R + alpha^2 B'P11 B not positive definite");
  Matrix Acl = A;
  Acl.noalias() -= B * e.Kx;
  linalg::RealSchurFactor<Scalar> sf(Acl, "Acl");
  e.closed_loop_radius = detail::schur_spectral_radius(sf.T(), sf.size());
  e.stabilising = e.closed_loop_radius < Scalar(1);
  e.Ta = a2 * sf.T();
  e.starts.clear();
  for (Eigen::Index b = 0; b < sf.block_count(); ++b) e.starts.push_back(sf.block_start(b));
  e.starts.push_back(sf.size());
  const Matrix PBz = res.P * plant_.Bzd;
  e.Hc.noalias() = e.Ta.transpose() * (sf.U().transpose() * PBz);
  e.L1 = a2 * llt.solve(B.transpose() * PBz);
  e.L2 = a2 * llt.solve(B.transpose() * sf.U());
  e.valid = true;
  return e;
}

template <typename Scalar>
bool ArLqrInfinite<Scalar>::select_alpha(Scalar alpha, Eigen::Index& k) const {
  if (!(alpha > Scalar(0))) return false;
  if (alpha >= Scalar(1)) {
    k = 0;
    return true;
  }
  if (alpha < opt_.alpha_min) return false;
  if (opt_.alpha_policy == AlphaPolicy::Exact) {
    k = exact_slot_;
    return true;
  }
  return grid_index(alpha, k);
}

template <typename Scalar>
bool ArLqrInfinite<Scalar>::grid_index(Scalar alpha, Eigen::Index& k) const {
  using std::ceil;
  using std::log;
  if (grid_size_ < 2) return false;
  // Grid entry k >= 1 is alpha = 1 - (1 - beta) r^(k - 1 - k0); the first one
  // below or at alpha: k - 1 - k0 = ceil(log((1 - alpha) / (1 - beta)) / log r).
  const Scalar r = opt_.alpha_grid_growth;
  Scalar kk = Scalar(1 + grid_k0_) + ceil(log((Scalar(1) - alpha) / (Scalar(1) - opt_.beta)) / log(r));
  if (!(kk >= Scalar(1))) kk = Scalar(1);
  if (!(kk < Scalar(grid_size_))) kk = Scalar(grid_size_ - 1);
  Eigen::Index ki = static_cast<Eigen::Index>(kk);
  while (ki < grid_size_ && entries_[static_cast<std::size_t>(ki)].alpha > alpha) ++ki;  // rounding guard
  while (ki > 1 && entries_[static_cast<std::size_t>(ki - 1)].alpha <= alpha) --ki;      // largest such
  if (ki >= grid_size_) return false;
  k = ki;
  return true;
}

template <typename Scalar>
Eigen::Index ArLqrInfinite<Scalar>::stabilising_above(Scalar alpha) const {
  Eigen::Index kb = grid_size_;  // first grid entry with alpha_k <= alpha (grid_size_: none)
  Eigen::Index k = 0;
  if (grid_index(alpha, k)) kb = k;
  while (kb > 1 && !(entries_[static_cast<std::size_t>(kb - 1)].alpha > alpha)) --kb;
  // Entry kb - 1 lies above alpha; raise_ skips the destabilising ones up to
  // alpha = 1 (entry 0, the stabilising plant LQR).
  const Eigen::Index above = kb - 1;
  return above <= 0 ? 0 : raise_[static_cast<std::size_t>(above)];
}

template <typename Scalar>
bool ArLqrInfinite<Scalar>::ensure_exact_entry(Scalar alpha) {
  Entry& slot = entries_[static_cast<std::size_t>(exact_slot_)];
  if (slot.valid && slot.alpha == alpha) return true;
  try {
    ++update_solves_;
    Entry e = make_entry(alpha, opt_.update_riccati);
    slot = std::move(e);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

template <typename Scalar>
void ArLqrInfinite<Scalar>::fill_model_diagnostics(typename Base::Diagnostics& d) {
  d.ar_order = static_cast<int>(nz_);
  Eigen::Index off = 0;
  for (Eigen::Index j = 0; j < ident_.channels(); ++j) {
    const auto& mdl = ident_.channel(j).model();
    d.ar_coefficients.segment(off, mdl.order()) = mdl.theta();
    d.channel_orders(j) = static_cast<int>(mdl.order());
    off += mdl.order();
  }
}

template <typename Scalar>
bool ArLqrInfinite<Scalar>::factor_models() {
  Scalar rho(0);
  for (Eigen::Index j = 0; j < ident_.channels(); ++j) {
    const auto& mdl = ident_.channel(j).model();
    const Eigen::Index nj = mdl.order();
    const auto th = mdl.theta();
    if (!th.allFinite()) return false;
    Matrix& H = companion_[static_cast<std::size_t>(nj - 1)];
    H.row(0) = th.transpose();
    auto& rs = schur_[static_cast<std::size_t>(nj - 1)];
    rs.computeFromHessenberg(H, eye_[static_cast<std::size_t>(nj - 1)], true);
    if (rs.info() != Eigen::Success) return false;
    S_[static_cast<std::size_t>(j)].topLeftCorner(nj, nj) = rs.matrixT();
    V_[static_cast<std::size_t>(j)].topLeftCorner(nj, nj) = rs.matrixU();
    rho = std::max(rho, detail::schur_spectral_radius(rs.matrixT(), nj));
  }
  rho_used_ = rho;
  if (!std::isfinite(static_cast<double>(rho_used_))) rho_used_ = std::numeric_limits<Scalar>::infinity();
  return true;
}

template <typename Scalar>
bool ArLqrInfinite<Scalar>::structured_gain(const Entry& e) {
  const Eigen::Index n = plant_.states();
  const Eigen::Index nb = static_cast<Eigen::Index>(e.starts.size()) - 1;
  Eigen::Index off = 0;
  for (Eigen::Index j = 0; j < ident_.channels(); ++j) {
    const Eigen::Index nj = ident_.channel(j).model().order();
    const Matrix& S = S_[static_cast<std::size_t>(j)];
    const Matrix& V = V_[static_cast<std::size_t>(j)];
    Eigen::Index col = 0;
    while (col < nj) {
      const Eigen::Index cs = (col + 1 < nj && S(col + 1, col) != Scalar(0)) ? 2 : 1;
      // Eh(:, c) <- Yh(:, 0:col) S(0:col, c): the part of (Yh S)(:, c) already known.
      if (col > 0)
        Eh_.block(0, off + col, n, cs).noalias() = Yh_.block(0, off, n, col) * S.block(0, col, col, cs);
      else
        Eh_.block(0, off, n, cs).setZero();
      for (Eigen::Index b = 0; b < nb; ++b) {
        const Eigen::Index sb = e.starts[static_cast<std::size_t>(b)];
        const Eigen::Index bs = e.starts[static_cast<std::size_t>(b) + 1] - sb;
        const Eigen::Index eb = sb + bs;
        Scalar rhs[4];
        Scalar M[4][4];
        for (Eigen::Index cc = 0; cc < cs; ++cc)
          for (Eigen::Index r = 0; r < bs; ++r)
            rhs[r + bs * cc] = e.Hc(sb + r, j) * V(0, col + cc) +
                               e.Ta.col(sb + r).head(eb).dot(Eh_.col(off + col + cc).head(eb));
        // (I - S_cc' kron W_bb) vec(y) = vec(rhs), W_bb = Ta(I_b, I_b)'.
        const int k = static_cast<int>(bs * cs);
        for (Eigen::Index cc = 0; cc < cs; ++cc)
          for (Eigen::Index r = 0; r < bs; ++r)
            for (Eigen::Index cc2 = 0; cc2 < cs; ++cc2)
              for (Eigen::Index r2 = 0; r2 < bs; ++r2)
                M[r + bs * cc][r2 + bs * cc2] =
                    (r == r2 && cc == cc2 ? Scalar(1) : Scalar(0)) -
                    S(col + cc2, col + cc) * e.Ta(sb + r2, sb + r);
        if (!detail::solve_small_system(M, rhs, k)) return false;
        for (Eigen::Index cc = 0; cc < cs; ++cc)
          for (Eigen::Index r = 0; r < bs; ++r) Yh_(sb + r, off + col + cc) = rhs[r + bs * cc];
        // Eh(I_b, c) += y S_cc.
        for (Eigen::Index cc = 0; cc < cs; ++cc)
          for (Eigen::Index r = 0; r < bs; ++r) {
            Scalar s(0);
            for (Eigen::Index kk = 0; kk < cs; ++kk) s += rhs[r + bs * kk] * S(col + kk, col + cc);
            Eh_(sb + r, off + col + cc) += s;
          }
      }
      col += cs;
    }
    // K_z,j = L1_j e1' + (L2 Eh_j) V_j'.
    LE_.leftCols(nj).noalias() = e.L2 * Eh_.middleCols(off, nj);
    Kz_.middleCols(off, nj).noalias() = LE_.leftCols(nj) * V.topLeftCorner(nj, nj).transpose();
    Kz_.col(off) += e.L1.col(j);
    off += nj;
  }
  return true;
}

template <typename Scalar>
bool ArLqrInfinite<Scalar>::naive_gain(Scalar alpha) {
  try {
    ++update_solves_;
    const auto aug = augment(plant_, ident_.A_z(), ident_.C_z(), Q_);
    linalg::RiccatiOptions<Scalar> o = opt_.update_riccati;
    o.alpha = alpha;
    const auto res = linalg::solve_dare(aug.A, aug.B, aug.Q, R_, o);
    const Eigen::Index n = plant_.states();
    naive_Kx_ = res.K.leftCols(n);
    Kz_.leftCols(nz_) = res.K.rightCols(nz_);
    if (!naive_Kx_.allFinite()) return false;
    Matrix Acl = plant_.Ad;
    Acl.noalias() -= plant_.Bd * naive_Kx_;
    rho_cl_ = linalg::spectral_radius(Acl);
    kx_src_ = -1;
    alpha_ = alpha;
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

template <typename Scalar>
void ArLqrInfinite<Scalar>::apply_plant(const Input& in, Eigen::Ref<Vector> u, FallbackReason why, const char* phase) {
  auto& d = this->mutable_diagnostics();
  u.noalias() = -entries_[0].Kx * in.state;
  this->set_fallback(why);
  d.alpha = Scalar(1);
  d.closed_loop_radius = entries_[0].closed_loop_radius;
  d.state_gain = entries_[0].Kx;
  d.disturbance_gain.setZero();
  d.phase = phase;
  if (why == FallbackReason::IdentificationNotReady) {
    d.ar_order = 0;
    d.disturbance_model_radius = Scalar(0);
  }
}

template <typename Scalar>
void ArLqrInfinite<Scalar>::apply_last(const Input& in, Eigen::Ref<Vector> u, const char* phase,
                                       FallbackReason why) {
  if (!has_last_) {
    apply_plant(in, u, why, phase);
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
  this->set_fallback(why);
  d.alpha = last_alpha_;
  d.closed_loop_radius = last_rho_cl_;
  d.state_gain = last_Kx_;
  d.disturbance_gain.setZero();
  d.disturbance_gain.leftCols(last_nz_) = last_Kz_.leftCols(last_nz_);
  d.phase = phase;
}

}  // namespace control
}  // namespace adastab
