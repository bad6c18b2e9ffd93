// adastab/baseline/lqr.hpp -- the linear-quadratic regulator as a comparator
// (thesis Sec. 5.1 and 5.2 inside the LQG, Sec. 5.4 stand-alone), behind the
// AdaptiveController interface, u = -K x.
//
// Designs (which one is selected by the constructor / options):
//  (a) SampledExact (default for a continuous plant x' = A x + B u): the
//      continuous cost int_0^inf (x'Qx + 2 x'N u + u'Ru) dt, evaluated EXACTLY
//      for a zero-order-held u, is the discrete cost
//          sum_k x_k'Qd x_k + 2 x_k'Nd u_k + u_k'Rd u_k
//      of discretize::zoh_cost (Van Loan 1978; Eq. (3.22) for Ad, Bd), and the
//      gain is the DARE gain of (Ad, Bd, Qd, Rd, Nd) (Eq. (3.34)):
//          K = (Rd + Bd'PBd)^-1 (Bd'PAd + Nd'),
//      "the discrete LQR of the sampled plant". x0'P x0 is then the exact
//      continuous cost of the sampled-data closed loop from x0.
//  (b) Discrete: a given discrete plant and stage cost (Ad, Bd, Qd, Rd[, Nd])
//      -> the DARE gain. This is what the thesis does for its comparators:
//      Eqs. (5.24)-(5.25) (Sec. 5.1) and (5.55) (Sec. 5.2) use Q and R per
//      sample with the ZOH plant (not the exact sampled cost of (a)).
//  (c) ContinuousCare: the CARE gain K = R^-1 (B'P + N') of the continuous
//      problem (Eqs. (4.14)-(4.15), Sec. 5.4), applied sampled with period h
//      -- what a user holding a continuous design does. It is optimal only as
//      h -> 0; the sampled closed loop Ad - Bd K (Ad, Bd = zoh(A, B, h)) is
//      reported and may even be unstable for a large h (not an error).
//  (d) Finite horizon i_T (options.horizon = Receding or TimeVarying, on the
//      discrete data of (a) or (b)): the backward recursion of Eq. (3.28)/
//      (3.29) (linalg::solve_dre), P(i_T) = options.terminal (default 0, as
//      in Eq. (3.28)), gains K(0), ..., K(i_T - 1).
//        Receding:    K(0) at every step (the MPC-style law of Alg. 3.3 step
//                     7-8 without a disturbance model). A short horizon may
//                     not stabilise (thesis Fig. 5.18): reported, not thrown.
//        TimeVarying: K(k) at the k-th update since construction/reset()
//                     (k counts every update() call, also those the base class
//                     skipped for a non-finite input, so k is sample time);
//                     for k >= i_T options.after_horizon selects the law:
//                     SteadyState (default) the infinite-horizon DARE gain of
//                     the same data, HoldLast K(i_T - 1) (with the default
//                     terminal weight 0 that is K = 0: open loop).
//
// Free function lqr_gain() does the design and returns an LqrDesign (gains,
// the discrete data they act on, the Riccati result, spectral radii); the
// Lqr controller is constructed from the same arguments (or an LqrDesign).
//
// Run time: u = -K x, one matrix-vector product; no allocation. The gain is
// constant per step, so u is non-finite only for a non-finite x (handled by
// the base class: last control held) or an overflowing product; then the
// fallback law is u = 0 (the uncontrolled plant), reported as
// NonFiniteControl. diagnostics().state_gain is the gain applied,
// diagnostics().spectral_radius is, for this baseline, the closed-loop
// spectral radius rho(Ad - Bd K) of that gain (there is no identified model).
//
// Preconditions (checked at construction; argument names as in the
// signatures): A/Ad square non-empty, B/Bd with its rows and >= 1 column,
// Q/Qd n x n symmetric PSD, R/Rd m x m symmetric PD, options.N empty or n x m
// (continuous N for (a)/(c), Nd for (b)) with [Q N; N' R] PSD, all finite;
// h finite > 0; options.horizon_steps >= 1 for a finite horizon;
// options.terminal empty or n x n finite symmetric PSD; options.riccati.N
// empty (use options.N); disturbance_size, parameter_size >= 0; (c) only with
// the infinite horizon; for every DARE/CARE solved: the pair stabilisable and
// (A, Q^{1/2}) detectable.
// @throws adastab::DimensionError     non-conforming sizes.
// @throws adastab::InvalidArgument    non-finite data, Q not PSD, R not PD,
//                                     h <= 0, bad options (names the option).
// @throws adastab::NotWellPosedError  not stabilisable ("(A, B)" / "(Ad, Bd)")
//                                     or not detectable ("(A, Q)" / "(Ad, Qd)").
// @throws adastab::NumericalError     a Riccati solver failed (see riccati.hpp).
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <vector>

#include "adastab/control/adaptive_controller.hpp"
#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/discretize/zoh.hpp"
#include "adastab/linalg/checks.hpp"
#include "adastab/linalg/riccati.hpp"

namespace adastab {
namespace baseline {

/// Design of the continuous-plant constructor / lqr_gain overload.
enum class LqrContinuousDesign {
  SampledExact,    ///< (a) DARE of the exactly sampled cost (zoh_cost)
  ContinuousCare,  ///< (c) CARE gain applied sampled
};

/// Horizon of the regulator.
enum class LqrHorizon {
  Infinite,     ///< constant DARE (or CARE) gain
  Receding,     ///< constant K(0) of the i_T-step recursion (Eq. (3.28))
  TimeVarying,  ///< K(k), k = updates since reset, then options.after_horizon
};

/// Law applied after the end of a TimeVarying horizon (k >= i_T).
enum class LqrAfterHorizon {
  SteadyState,  ///< the infinite-horizon DARE gain of the same data
  HoldLast,     ///< K(i_T - 1)
};

template <typename Scalar>
struct LqrOptions {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  /// Cross weight of the cost (continuous N for a continuous plant, Nd for a
  /// discrete one); empty = 0.
  Matrix N;
  LqrContinuousDesign continuous_design = LqrContinuousDesign::SampledExact;
  LqrHorizon horizon = LqrHorizon::Infinite;
  /// i_T of a finite horizon (>= 1); ignored for Infinite.
  int horizon_steps = 0;
  /// Terminal weight P(i_T) (n x n PSD); empty = 0 (Eq. (3.28)).
  Matrix terminal;
  LqrAfterHorizon after_horizon = LqrAfterHorizon::SteadyState;
  /// Sizes of in.disturbance / in.parameters the loop passes (read and
  /// ignored), so that a scenario can swap this baseline for an adaptive
  /// controller without changing its inputs.
  Eigen::Index disturbance_size = 0;
  Eigen::Index parameter_size = 0;
  /// Options of the DARE/CARE (alpha < 1 gives the discounted LQR of
  /// Eq. (3.46); N must stay empty here, use LqrOptions::N).
  linalg::RiccatiOptions<Scalar> riccati;
};

/// Result of lqr_gain(): what a regulator applies and the data behind it.
template <typename Scalar>
struct LqrDesign {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  enum class Kind { SampledExact, Discrete, ContinuousCare };
  Kind kind = Kind::Discrete;
  LqrHorizon horizon = LqrHorizon::Infinite;
  LqrAfterHorizon after_horizon = LqrAfterHorizon::SteadyState;
  Scalar h = Scalar(0);  ///< sampling period (0 for a discrete plant)
  Matrix Ad, Bd;         ///< the discrete plant the gain is applied to
  /// The discrete stage cost the DARE/DRE used ((a): zoh_cost, (b): given);
  /// for (c) the continuous Q, R, N of the CARE.
  Matrix Qd, Rd, Nd;
  /// The constant gain: Infinite -> DARE/CARE gain; Receding -> K(0);
  /// TimeVarying -> the law after the horizon (steady DARE gain or K(i_T-1)).
  Matrix K;
  /// Riccati solution behind K when it is an infinite-horizon gain (P, K,
  /// closed-loop eigenvalues, residual); default-constructed otherwise.
  linalg::RiccatiResult<Scalar> riccati;
  bool has_riccati = false;
  /// Finite horizon: K(0), ..., K(i_T - 1) of Eq. (3.28) and P(0).
  std::vector<Matrix> K_finite;
  Matrix P0_finite;
  /// rho(Ad - Bd K) of K, and of each K(k) (finite horizon).
  Scalar spectral_radius = Scalar(0);
  std::vector<Scalar> spectral_radius_finite;

  Eigen::Index states() const { return Ad.rows(); }
  Eigen::Index inputs() const { return Bd.cols(); }
};

namespace lqr_detail {

template <typename Scalar>
using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

/// Sizes, finiteness, Q PSD, R PD, N sizes, with the caller's names.
template <typename Scalar>
void validate_lq(const Mat<Scalar>& A, const Mat<Scalar>& B, const Mat<Scalar>& Q, const Mat<Scalar>& R,
                 const Mat<Scalar>& N, const char* a, const char* b, const char* q, const char* r) {
  require_square(a, A);
  const Eigen::Index n = A.rows();
  if (B.rows() != n || B.cols() < 1)
    throw DimensionError(b, "must have " + std::to_string(n) + " rows and >= 1 column (is " +
                                adastab::detail::dims(B.rows(), B.cols()) + ")");
  const Eigen::Index m = B.cols();
  require_size(q, Q, n, n);
  require_size(r, R, m, m);
  if (N.size() != 0) require_size("options.N", N, n, m);
  require_finite(a, A);
  require_finite(b, B);
  require_finite(q, Q);
  require_finite(r, R);
  require_finite("options.N", N);
  require_positive_semidefinite(q, Q);
  require_positive_definite(r, R);
}

template <typename Scalar>
void validate_options(const LqrOptions<Scalar>& o, Eigen::Index n) {
  if (o.riccati.N.size() != 0)
    throw InvalidArgument("options.riccati.N", "must be empty (give the cross weight as options.N)");
  if (o.horizon != LqrHorizon::Infinite) {
    if (o.horizon_steps < 1)
      throw InvalidArgument("options.horizon_steps", "must be >= 1 for a finite horizon (is " +
                                                         std::to_string(o.horizon_steps) + ")");
    if (o.terminal.size() != 0) {
      require_size("options.terminal", o.terminal, n, n);
      require_finite("options.terminal", o.terminal);
      require_positive_semidefinite("options.terminal", o.terminal);
    }
  }
  if (o.disturbance_size < 0) throw InvalidArgument("options.disturbance_size", "must be >= 0");
  if (o.parameter_size < 0) throw InvalidArgument("options.parameter_size", "must be >= 0");
}

/// Re-throws the solver's well-posedness errors under the caller's names.
template <typename F>
auto renamed(F&& solve, const std::string& pair_ab, const std::string& pair_aq, const std::string& note) {
  try {
    return solve();
  } catch (const NotWellPosedError& e) {
    if (e.argument() == "(A, B)") throw NotWellPosedError(pair_ab, "must be stabilisable" + note + " [" + e.what() + "]");
    if (e.argument() == "(A, Q)") throw NotWellPosedError(pair_aq, "must be detectable" + note + " [" + e.what() + "]");
    throw;
  }
}

template <typename Scalar>
Scalar closed_loop_radius(const Mat<Scalar>& Ad, const Mat<Scalar>& Bd, const Mat<Scalar>& K) {
  Mat<Scalar> Acl = Ad;
  Acl.noalias() -= Bd * K;
  if (!Acl.allFinite()) throw NumericalError("lqr_gain: closed-loop matrix Ad - Bd K is not finite");
  return linalg::spectral_radius(Acl);
}

/// Infinite and/or finite horizon on discrete data (designs (a), (b), (d)).
template <typename Scalar>
void design_discrete(LqrDesign<Scalar>& d, const LqrOptions<Scalar>& o, const char* ab, const char* aq,
                     const std::string& note) {
  const Eigen::Index n = d.Ad.rows();
  linalg::RiccatiOptions<Scalar> ro = o.riccati;
  ro.N = d.Nd;
  const bool need_dare =
      o.horizon == LqrHorizon::Infinite ||
      (o.horizon == LqrHorizon::TimeVarying && o.after_horizon == LqrAfterHorizon::SteadyState);
  if (need_dare) {
    d.riccati = renamed([&] { return linalg::solve_dare(d.Ad, d.Bd, d.Qd, d.Rd, ro); }, ab, aq, note);
    d.has_riccati = true;
    d.K = d.riccati.K;
  }
  if (o.horizon != LqrHorizon::Infinite) {
    linalg::DreOptions<Scalar> dro;
    dro.N = d.Nd;
    const Mat<Scalar> PT = o.terminal.size() != 0 ? o.terminal : Mat<Scalar>::Zero(n, n);
    linalg::DreResult<Scalar> dre = linalg::solve_dre(d.Ad, d.Bd, d.Qd, d.Rd, o.horizon_steps, PT, dro);
    d.K_finite = std::move(dre.K);
    d.P0_finite = std::move(dre.P0);
    d.spectral_radius_finite.reserve(d.K_finite.size());
    for (const auto& Kk : d.K_finite) d.spectral_radius_finite.push_back(closed_loop_radius<Scalar>(d.Ad, d.Bd, Kk));
    if (o.horizon == LqrHorizon::Receding) d.K = d.K_finite.front();
    if (o.horizon == LqrHorizon::TimeVarying && o.after_horizon == LqrAfterHorizon::HoldLast)
      d.K = d.K_finite.back();
  }
  d.spectral_radius = closed_loop_radius<Scalar>(d.Ad, d.Bd, d.K);
}

}  // namespace lqr_detail

/// Design (b) [and (d)]: LQR of the discrete plant (Ad, Bd) with the stage
/// cost x'Qd x + 2 x'Nd u + u'Rd u (Nd = options.N). See the header comment.
template <typename DA, typename DB, typename DQ, typename DR>
LqrDesign<typename DA::Scalar> lqr_gain(const Eigen::MatrixBase<DA>& Ad, const Eigen::MatrixBase<DB>& Bd,
                                        const Eigen::MatrixBase<DQ>& Qd, const Eigen::MatrixBase<DR>& Rd,
                                        const LqrOptions<typename DA::Scalar>& options = {}) {
  using Scalar = typename DA::Scalar;
  using Matrix = lqr_detail::Mat<Scalar>;
  LqrDesign<Scalar> d;
  d.kind = LqrDesign<Scalar>::Kind::Discrete;
  d.horizon = options.horizon;
  d.after_horizon = options.after_horizon;
  d.Ad = Ad;
  d.Bd = Bd;
  d.Qd = Qd;
  d.Rd = Rd;
  lqr_detail::validate_lq<Scalar>(d.Ad, d.Bd, d.Qd, d.Rd, options.N, "Ad", "Bd", "Qd", "Rd");
  lqr_detail::validate_options(options, d.Ad.rows());
  d.Nd = options.N.size() != 0 ? options.N : Matrix::Zero(d.Ad.rows(), d.Bd.cols());
  lqr_detail::design_discrete(d, options, "(Ad, Bd)", "(Ad, Qd)", "");
  return d;
}

/// Designs (a) (options.continuous_design = SampledExact, default) and (c)
/// (ContinuousCare) [and (d) with (a)] for the continuous plant x' = A x + B u
/// sampled with period h and the cost int x'Qx + 2x'Nu + u'Ru dt.
template <typename DA, typename DB, typename DQ, typename DR>
LqrDesign<typename DA::Scalar> lqr_gain(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                                        const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
                                        typename DA::Scalar h,
                                        const LqrOptions<typename DA::Scalar>& options = {}) {
  using Scalar = typename DA::Scalar;
  using Matrix = lqr_detail::Mat<Scalar>;
  require_positive("h", h);
  const Matrix Ac = A, Bc = B, Qc = Q, Rc = R;
  lqr_detail::validate_lq<Scalar>(Ac, Bc, Qc, Rc, options.N, "A", "B", "Q", "R");
  lqr_detail::validate_options(options, Ac.rows());
  const Eigen::Index n = Ac.rows(), m = Bc.cols();
  const Matrix Nc = options.N.size() != 0 ? options.N : Matrix::Zero(n, m);
  LqrDesign<Scalar> d;
  d.h = h;
  d.horizon = options.horizon;
  d.after_horizon = options.after_horizon;
  if (options.continuous_design == LqrContinuousDesign::SampledExact) {
    d.kind = LqrDesign<Scalar>::Kind::SampledExact;
    auto c = discretize::zoh_cost(Ac, Bc, Qc, Rc, Nc, h);
    d.Ad = std::move(c.Ad);
    d.Bd = std::move(c.Bd);
    d.Qd = std::move(c.Qd);
    d.Rd = std::move(c.Rd);
    d.Nd = std::move(c.Nd);
    lqr_detail::design_discrete(d, options, "(A, B)", "(A, Q)",
                                " after the zero-order hold with period h (Ad, Bd, Qd of zoh_cost)");
    return d;
  }
  if (options.horizon != LqrHorizon::Infinite)
    throw InvalidArgument("options.horizon",
                          "must be Infinite for the ContinuousCare design (a finite horizon is a "
                          "discrete recursion: use SampledExact)");
  d.kind = LqrDesign<Scalar>::Kind::ContinuousCare;
  linalg::RiccatiOptions<Scalar> ro = options.riccati;
  ro.N = Nc;
  d.riccati = lqr_detail::renamed([&] { return linalg::solve_care(Ac, Bc, Qc, Rc, ro); }, "(A, B)", "(A, Q)",
                                  " (continuous time)");
  d.has_riccati = true;
  d.K = d.riccati.K;
  auto z = discretize::zoh(Ac, Bc, h);
  d.Ad = std::move(z.Ad);
  d.Bd = std::move(z.Bd);
  d.Qd = Qc;
  d.Rd = Rc;
  d.Nd = Nc;
  d.spectral_radius = lqr_detail::closed_loop_radius<Scalar>(d.Ad, d.Bd, d.K);
  return d;
}

/// The LQR as an AdaptiveController (state feedback, u = -K x).
template <typename Scalar>
class Lqr final : public AdaptiveController<Scalar> {
  using Base = AdaptiveController<Scalar>;

 public:
  using Vector = typename Base::Vector;
  using Matrix = typename Base::Matrix;
  using Input = typename Base::Input;
  using Options = LqrOptions<Scalar>;
  using Design = LqrDesign<Scalar>;

  /// Design (b)/(d): discrete plant (Ad, Bd), stage cost (Qd, Rd, options.N).
  template <typename DA, typename DB, typename DQ, typename DR>
  Lqr(const Eigen::MatrixBase<DA>& Ad, const Eigen::MatrixBase<DB>& Bd, const Eigen::MatrixBase<DQ>& Qd,
      const Eigen::MatrixBase<DR>& Rd, const Options& options = Options())
      : Lqr(lqr_gain(Ad, Bd, Qd, Rd, options), options.disturbance_size, options.parameter_size) {}

  /// Designs (a)/(c)/(d): continuous plant sampled with period h.
  template <typename DA, typename DB, typename DQ, typename DR>
  Lqr(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DQ>& Q,
      const Eigen::MatrixBase<DR>& R, Scalar h, const Options& options = Options())
      : Lqr(lqr_gain(A, B, Q, R, h, options), options.disturbance_size, options.parameter_size) {}

  /// From a design computed by lqr_gain() (e.g. shared with an LQG).
  /// @throws DimensionError / InvalidArgument on an inconsistent design.
  explicit Lqr(Design design, Eigen::Index disturbance_size = 0, Eigen::Index parameter_size = 0)
      : Base(checked(design).states(), design.inputs(), disturbance_size, parameter_size),
        design_(std::move(design)) {
    init_diagnostics();
  }

  const char* name() const noexcept override { return "Lqr"; }
  const Design& design() const noexcept { return design_; }
  /// The gain applied at the last update (before the first: the first gain).
  const Matrix& gain() const noexcept { return this->diagnostics().state_gain; }
  /// rho(Ad - Bd K) of that gain (sampled closed loop).
  Scalar closed_loop_spectral_radius() const noexcept { return this->diagnostics().spectral_radius; }

 protected:
  void compute_control(const Input& in, Eigen::Ref<Vector> u) override {
    auto& d = this->mutable_diagnostics();
    long long index = -1;  // -1: the constant gain design_.K, k >= 0: K(k)
    if (design_.horizon == LqrHorizon::TimeVarying) {
      const long long k = d.updates;  // sample index since construction / reset()
      if (k < static_cast<long long>(design_.K_finite.size())) index = k;
    }
    select(index);
    u.noalias() = gain_of(index) * in.state;
    u = -u;
  }

  /// The gain is constant: u is non-finite only if K x overflowed. Nothing
  /// better than the uncontrolled plant is defined then.
  void fallback_control(const Input&, Eigen::Ref<Vector> u) override { u.setZero(); }

  void do_reset() override { init_diagnostics(); }

 private:
  static const Design& checked(const Design& d) {
    require_square("design.Ad", d.Ad);
    const Eigen::Index n = d.Ad.rows();
    if (d.Bd.rows() != n || d.Bd.cols() < 1)
      throw DimensionError("design.Bd", "must have " + std::to_string(n) + " rows and >= 1 column");
    require_size("design.K", d.K, d.Bd.cols(), n);
    require_finite("design.K", d.K);
    if (d.horizon == LqrHorizon::TimeVarying) {
      if (d.K_finite.empty() || d.spectral_radius_finite.size() != d.K_finite.size())
        throw InvalidArgument("design.K_finite", "must hold the i_T >= 1 gains of a TimeVarying design");
      for (const auto& Kk : d.K_finite) require_size("design.K_finite", Kk, d.Bd.cols(), n);
    }
    return d;
  }
  const Matrix& gain_of(long long index) const noexcept {
    return index < 0 ? design_.K : design_.K_finite[static_cast<std::size_t>(index)];
  }
  /// Publishes gain `index` in the diagnostics (copies only on a change;
  /// same size, so no allocation).
  void select(long long index) {
    auto& d = this->mutable_diagnostics();
    if (index == current_) return;
    current_ = index;
    d.state_gain = gain_of(index);
    if (index >= 0) {
      d.spectral_radius = design_.spectral_radius_finite[static_cast<std::size_t>(index)];
      d.phase = "finite horizon K(k)";
      return;
    }
    d.spectral_radius = design_.spectral_radius;
    switch (design_.horizon) {
      case LqrHorizon::Infinite: d.phase = "infinite horizon"; break;
      case LqrHorizon::Receding: d.phase = "receding horizon K(0)"; break;
      case LqrHorizon::TimeVarying:
        d.phase = design_.after_horizon == LqrAfterHorizon::SteadyState ? "after horizon: steady-state gain"
                                                                        : "after horizon: last gain held";
        break;
    }
  }
  void init_diagnostics() {
    current_ = -2;  // nothing published yet
    select(design_.horizon == LqrHorizon::TimeVarying ? 0 : -1);
  }

  Design design_;
  long long current_ = -2;
};

}  // namespace baseline
}  // namespace adastab
