// adastab/control/registry.hpp -- every controller, adaptive or comparator,
// constructible by name from one problem description (DESIGN.md section 4:
// "a scenario can swap controllers by name").
//
//   ControlProblem<double> p;           // plant, cost, sampling, limits, sensors
//   p.A = ...; p.B = ...; p.Bz = ...; p.Q = ...; p.R = ...; p.h = 0.005;
//   auto c = make_controller<double>("ar_lqr_finite", p);
//   for (...) u = c->update({t, x, z});
//
// Names (stable: scripts and the examples' --json output rely on them):
//   adaptive:   ar_lqr_finite, ar_lqr_infinite, lyapunov_switching, policy_iteration
//   comparators: lqr, lqg, hinf, passive, optimal_passive, open_loop_optimal,
//                clipped_lqr, skyhook
// (the comparators are registered by adastab/baseline/registry.hpp, which
// includes this header; include that one to get every name.)
//
// Each factory reads only the fields its design needs and throws
// InvalidArgument naming the missing or invalid field ("problem.K0", ...), so
// a scenario fills in what its controllers use. A user registers their own
// law with ControllerRegistry::add(); the registry is a value (copy it, extend
// it), not a global singleton, so tests and threads do not interfere.
//
// Plant convention shared by all factories (continuous time, Eqs. (3.21),
// (3.69), (4.1)):
//     x' = A x + B u + sum_j u_j Bbil_j x + Bz z,      y = C x + D u + Dz z + v.
// Active designs use B; semi-active designs use the bilinear matrices Bbil_j
// (then B may be empty). Costs are continuous: J = int x'Qx + 2x'Nu + u'Ru dt.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "adastab/control/adaptive_controller.hpp"
#include "adastab/control/ar_lqr_finite.hpp"
#include "adastab/control/ar_lqr_infinite.hpp"
#include "adastab/control/lyapunov_switching.hpp"
#include "adastab/control/policy_iteration.hpp"
#include "adastab/core/error.hpp"
#include "adastab/identify/parametric.hpp"
// The comparators' option types are fields of ControlProblem, so that one
// problem value configures every controller a scenario may swap in.
#include "adastab/baseline/clipped_lqr.hpp"
#include "adastab/baseline/hinf.hpp"
#include "adastab/baseline/lqg.hpp"
#include "adastab/baseline/lqr.hpp"
#include "adastab/baseline/open_loop_optimal.hpp"
#include "adastab/baseline/optimal_passive.hpp"
#include "adastab/baseline/skyhook.hpp"

namespace adastab {

/// Everything a factory may need to design a controller. Fields a design does
/// not use are ignored; empty matrices mean "not given".
template <typename Scalar>
struct ControlProblem {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

  // --- plant (continuous time) ---
  Matrix A;                      ///< n x n
  Matrix B;                      ///< n x m active input (empty for semi-active plants)
  std::vector<Matrix> bilinear;  ///< semi-active: m matrices Bbil_j (n x n), Eq. (3.69)
  Matrix Bz;                     ///< n x n_d disturbance input
  Vector u_min, u_max;           ///< control limits (semi-active: required; active: saturation if given)

  // --- sensors and noise (output-feedback designs: lqg, hinf) ---
  Matrix C;   ///< n_y x n measurement matrix
  Matrix D;   ///< n_y x m feedthrough of u (empty: zero)
  Matrix Dz;  ///< n_y x n_d feedthrough of the disturbance (empty: zero)
  Matrix G;   ///< n x n_w process-noise input of the SAMPLED model (empty: identity)
  Matrix W;   ///< n_w x n_w process-noise covariance per sample (Eqs. (5.29), (5.48))
  Matrix V;   ///< n_y x n_y measurement-noise covariance per sample
  bool measurement_delay = false;  ///< one-sample sensor delay (Sec. 5.2, tau = h)

  // --- cost and sampling ---
  Matrix Q;       ///< n x n state weight
  Matrix R;       ///< m x m control weight
  Matrix N;       ///< n x m cross weight (empty: zero)
  Scalar h = 0;   ///< sampling period [s]
  int horizon = 300;  ///< finite-horizon designs: i_T steps

  // --- controller-specific data ---
  Vector u0;      ///< semi-active base / passive control (physical units; passive: empty = u_max)
  Matrix K0;      ///< policy iteration: initial stabilising gain, u = -K0 x
  std::shared_ptr<const identify::ParametricDisturbanceModel<Scalar>> disturbance_model;  ///< lyapunov_switching
  Vector x0;                     ///< open_loop_optimal: initial state
  Matrix disturbance_trajectory; ///< open_loop_optimal: n_d x N known z(k h), held over each interval
  Matrix S_abs, S_rel;           ///< skyhook: m x n absolute / relative damper-velocity rows

  control::ArLqrFiniteOptions<Scalar> ar_lqr_finite;
  control::ArLqrInfiniteOptions<Scalar> ar_lqr_infinite;
  LyapunovSwitchingOptions<Scalar> lyapunov_switching;
  PolicyIterationOptions<Scalar> policy_iteration;
  baseline::LqrOptions<Scalar> lqr;                          ///< its N, disturbance_size are set from the problem
  baseline::OptimalPassiveOptions<Scalar> optimal_passive;
  baseline::ClippedLqrOptions<Scalar> clipped_lqr;
  baseline::SkyhookOptions<Scalar> skyhook;
  baseline::OpenLoopOptions open_loop_optimal;
  baseline::LqgOptions<Scalar> lqg;  ///< its kalman.delay is set from measurement_delay
  baseline::HinfOptions<Scalar> hinf;

  Eigen::Index states() const noexcept { return A.rows(); }
  Eigen::Index inputs() const noexcept {
    return B.size() > 0 ? B.cols() : static_cast<Eigen::Index>(bilinear.size());
  }
};

/// Name -> factory map. Problem defaults to ControlProblem<Scalar>; a study
/// with richer data can use its own type.
template <typename Scalar, typename Problem = ControlProblem<Scalar>>
class ControllerRegistry {
 public:
  using Controller = AdaptiveController<Scalar>;
  using Factory = std::function<std::unique_ptr<Controller>(const Problem&)>;

  /// Registers (or replaces) a factory.
  /// @throws InvalidArgument("name") when the name is empty, InvalidArgument("factory") when empty.
  void add(const std::string& name, Factory factory, std::string description = {}) {
    if (name.empty()) throw InvalidArgument("name", "must not be empty");
    if (!factory) throw InvalidArgument("factory", "must be callable");
    entries_[name] = Entry{std::move(factory), std::move(description)};
  }

  bool contains(const std::string& name) const { return entries_.count(name) != 0; }

  /// Registered names, sorted.
  std::vector<std::string> names() const {
    std::vector<std::string> v;
    for (const auto& e : entries_) v.push_back(e.first);
    return v;
  }

  const std::string& description(const std::string& name) const { return find(name).description; }

  /// Designs the named controller for the problem.
  /// @throws InvalidArgument("name") for an unknown name (the message lists the
  ///         known ones); whatever the design throws for an unusable problem.
  std::unique_ptr<Controller> create(const std::string& name, const Problem& problem) const {
    return find(name).factory(problem);
  }

 private:
  struct Entry {
    Factory factory;
    std::string description;
  };
  const Entry& find(const std::string& name) const {
    const auto it = entries_.find(name);
    if (it == entries_.end()) {
      std::string known;
      for (const auto& e : entries_) known += (known.empty() ? "" : ", ") + e.first;
      throw InvalidArgument("name", "unknown controller '" + name + "' (known: " + known + ")");
    }
    return it->second;
  }
  std::map<std::string, Entry> entries_;
};

namespace detail {
namespace registry {

template <typename Scalar>
void require_given(const char* field, const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& M,
                   const char* controller) {
  if (M.size() == 0)
    throw InvalidArgument(std::string("problem.") + field,
                          std::string("must be given for controller '") + controller + "'");
}
template <typename Scalar>
void require_given(const char* field, const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& v, const char* controller) {
  if (v.size() == 0)
    throw InvalidArgument(std::string("problem.") + field,
                          std::string("must be given for controller '") + controller + "'");
}
template <typename Scalar>
void require_sampling(Scalar h, const char* controller) {
  if (!(h > Scalar(0)) || !std::isfinite(static_cast<double>(h)))
    throw InvalidArgument("problem.h", std::string("must be finite and > 0 for controller '") + controller + "'");
}

/// Active designs: the disturbance input may be omitted (no disturbance channel).
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> disturbance_input(const ControlProblem<Scalar>& p) {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  return p.Bz.size() > 0 ? p.Bz : Matrix::Zero(p.A.rows(), 0);
}

template <typename Scalar>
void apply_limits(const ControlProblem<Scalar>& p, AdaptiveController<Scalar>& c) {
  if (p.u_min.size() > 0 || p.u_max.size() > 0) {
    require_given<Scalar>("u_min", p.u_min, c.name());
    require_given<Scalar>("u_max", p.u_max, c.name());
    c.set_saturation(p.u_min, p.u_max);
  }
}

}  // namespace registry
}  // namespace detail

/// Adds the four adaptive controllers of Chapters 3-4 to a registry.
template <typename Scalar>
void register_adaptive_controllers(ControllerRegistry<Scalar>& r) {
  using P = ControlProblem<Scalar>;
  using Ptr = std::unique_ptr<AdaptiveController<Scalar>>;
  namespace rg = detail::registry;
  r.add(
      "ar_lqr_finite",
      [](const P& p) -> Ptr {
        rg::require_given<Scalar>("A", p.A, "ar_lqr_finite");
        rg::require_given<Scalar>("B", p.B, "ar_lqr_finite");
        rg::require_given<Scalar>("Bz", p.Bz, "ar_lqr_finite");
        rg::require_sampling(p.h, "ar_lqr_finite");
        auto o = p.ar_lqr_finite;
        o.horizon = p.horizon;
        auto c = std::make_unique<control::ArLqrFinite<Scalar>>(p.A, p.B, p.Bz, p.h, p.Q, p.R, o);
        rg::apply_limits(p, *c);
        return c;
      },
      "finite-horizon LQR with AR disturbance identification (Sec. 3.2, Alg. 3.3)");
  r.add(
      "ar_lqr_infinite",
      [](const P& p) -> Ptr {
        rg::require_given<Scalar>("A", p.A, "ar_lqr_infinite");
        rg::require_given<Scalar>("B", p.B, "ar_lqr_infinite");
        rg::require_given<Scalar>("Bz", p.Bz, "ar_lqr_infinite");
        rg::require_sampling(p.h, "ar_lqr_infinite");
        auto c = std::make_unique<control::ArLqrInfinite<Scalar>>(p.A, p.B, p.Bz, p.h, p.Q, p.R, p.ar_lqr_infinite);
        rg::apply_limits(p, *c);
        return c;
      },
      "infinite-horizon alpha-shift LQR with AR disturbance identification (Sec. 3.3, Alg. 3.4)");
  r.add(
      "lyapunov_switching",
      [](const P& p) -> Ptr {
        rg::require_given<Scalar>("A", p.A, "lyapunov_switching");
        if (p.bilinear.empty())
          throw InvalidArgument("problem.bilinear", "must hold the semi-active matrices B_j for 'lyapunov_switching'");
        rg::require_given<Scalar>("u_min", p.u_min, "lyapunov_switching");
        rg::require_given<Scalar>("u_max", p.u_max, "lyapunov_switching");
        rg::require_given<Scalar>("u0", p.u0, "lyapunov_switching");
        const auto Bz = rg::disturbance_input(p);
        return std::make_unique<LyapunovSwitching<Scalar>>(p.A, p.bilinear, Bz, p.u_min, p.u_max, p.Q, p.u0,
                                                                    p.disturbance_model, p.lyapunov_switching);
      },
      "semi-active Lyapunov switching with a parametric disturbance model (Sec. 3.4, Alg. 3.5)");
  r.add(
      "policy_iteration",
      [](const P& p) -> Ptr {
        rg::require_given<Scalar>("B", p.B, "policy_iteration");
        rg::require_given<Scalar>("K0", p.K0, "policy_iteration");
        auto c = std::make_unique<PolicyIteration<Scalar>>(p.B, p.Q, p.R, p.K0, p.policy_iteration);
        rg::apply_limits(p, *c);
        return c;
      },
      "continuous-time policy iteration from measured costs (Sec. 4.1, Alg. 4.1)");
}

}  // namespace adastab
