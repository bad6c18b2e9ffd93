// adastab/registry/registry.hpp -- every controller, adaptive or comparator,
// constructible by name from one problem description, so that a scenario can
// swap controllers by name. The registry is its own
// component (CMake target adastab::registry), above control/ and baseline/:
// this header needs only the controller interface and the core headers; the
// factories, which include the controllers' and comparators' headers, are
// compiled in the library (src/registry/, one file per factory).
//
//   #include "adastab/registry/registry.hpp"
//   adastab::ControlProblem<double> p;  // plant, cost, sampling, limits, sensors
//   p.A = ...; p.B = ...; p.Bz = ...; p.Q = ...; p.R = ...; p.h = 0.005;
//   const auto reg = adastab::default_registry<double>();
//   auto c = reg.create("ar_lqr_finite", p);   // std::unique_ptr<AdaptiveController<double>>
//   for (...) u = c->update({t, x, z});
//
// Names (stable: scripts and the examples' --json output rely on them), with
// the option block each one takes and the header that defines it:
//   ar_lqr_finite       control::ArLqrFiniteOptions<double>   control/ar_lqr_finite.hpp
//   ar_lqr_infinite     control::ArLqrInfiniteOptions<double> control/ar_lqr_infinite.hpp
//   lyapunov_switching  LyapunovSwitchingOptions<double>      control/lyapunov_switching.hpp
//   policy_iteration    PolicyIterationOptions<double>        control/policy_iteration.hpp
//   lqr                 baseline::LqrOptions<double>          baseline/lqr.hpp
//   lqg                 baseline::LqgOptions<double>          baseline/lqg.hpp
//   hinf                baseline::HinfOptions<double>         baseline/hinf.hpp
//   passive             baseline::PassiveOptions<double>      baseline/passive.hpp
//   optimal_passive     baseline::OptimalPassiveOptions<double> baseline/optimal_passive.hpp
//   open_loop_optimal   baseline::OpenLoopOptions             baseline/open_loop_optimal.hpp
//   clipped_lqr         baseline::ClippedLqrOptions<double>   baseline/clipped_lqr.hpp
//   skyhook             baseline::SkyhookOptions<double>      baseline/skyhook.hpp
// adastab/registry/factories.hpp declares each factory as a function
// (registry::make_lqg, ...) and lists the problem fields it reads.
//
// Options. A design's option block is given by controller name, type-erased,
// so that ControlProblem does not depend on the option types (and this header
// on the controllers' headers); the caller includes the header of the block it
// sets:
//   #include "adastab/baseline/lqg.hpp"
//   adastab::baseline::LqgOptions<double> o;
//   o.initial_estimate = adastab::baseline::LqgInitialEstimate::Prior;
//   p.options["lqg"] = o;                     // read by create("lqg", p) only
// A name without an entry gets the default options. An entry of another type
// than the name takes throws InvalidArgument("problem.options[\"lqg\"]"). Some
// fields of a block are set from the problem and override what it holds (so
// one problem value means one design): ar_lqr_finite's horizon (from
// problem.horizon); lqr's N (from problem.N when given), disturbance_size
// (from Bz) and horizon_steps (from problem.horizon when 0 and the horizon is
// finite); lqg's kalman.delay (from measurement_delay) and lqr.N (from the
// sampled cost); the semi-active comparators' parameter_size (from
// disturbance_model).
//
// Each factory reads only the fields its design needs and throws
// InvalidArgument naming the missing or invalid field ("problem.K0", ...), so
// a scenario fills in what its controllers use. A user registers their own
// law with ControllerRegistry::add(); the registry is a value (copy it, extend
// it), not a global singleton, so tests and threads do not interfere. A user
// law may read its own option block with problem.options_for<MyOptions>("name").
//
// Scalar types: ControlProblem and ControllerRegistry are templates, usable
// with any Scalar and a user's own factories; the built-in factories
// (default_registry, register_adaptive_controllers, register_baselines,
// factories.hpp) are compiled for double only, as the library instantiates
// only double (another Scalar is a compile-time error naming this).
//
// Plant convention shared by all factories (continuous time, Eqs. (3.21),
// (3.69), (4.1)):
//     x' = A x + B u + sum_j u_j Bbil_j x + Bz z,      y = C x + D u + Dz z + v.
// Active designs use B; semi-active designs use the bilinear matrices Bbil_j
// (then B may be empty). Costs are continuous: J = int x'Qx + 2x'Nu + u'Ru dt.
#pragma once

#include <Eigen/Core>
#include <any>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "adastab/control/adaptive_controller.hpp"
#include "adastab/core/error.hpp"

namespace adastab {

namespace identify {
template <typename Scalar>
class ParametricDisturbanceModel;  // identify/parametric.hpp (Alg. 3.2)
}  // namespace identify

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
  /// lyapunov_switching (and the parameter inputs the semi-active comparators accept).
  std::shared_ptr<const identify::ParametricDisturbanceModel<Scalar>> disturbance_model;
  Vector x0;                     ///< open_loop_optimal: initial state
  Matrix disturbance_trajectory; ///< open_loop_optimal: n_d x N known z(k h), held over each interval
  Matrix S_abs, S_rel;           ///< skyhook: m x n absolute / relative damper-velocity rows

  /// Option blocks by controller name (the table in the header comment gives
  /// each name's type); a name without an entry uses the default options.
  std::map<std::string, std::any> options;

  /// The option block stored for `controller`, or a default-constructed one.
  /// @throws InvalidArgument("problem.options[\"<controller>\"]") when the entry
  ///         holds another type than Options.
  template <typename Options>
  Options options_for(const std::string& controller) const;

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
  void add(const std::string& name, Factory factory, std::string description = {});

  bool contains(const std::string& name) const { return entries_.count(name) != 0; }

  /// Registered names, sorted.
  std::vector<std::string> names() const;

  /// @throws InvalidArgument("name") for an unknown name.
  const std::string& description(const std::string& name) const;

  /// Designs the named controller for the problem.
  /// @throws InvalidArgument("name") for an unknown name (the message lists the
  ///         known ones); whatever the design throws for an unusable problem.
  std::unique_ptr<Controller> create(const std::string& name, const Problem& problem) const;

 private:
  struct Entry {
    Factory factory;
    std::string description;
  };
  const Entry& find(const std::string& name) const;
  std::map<std::string, Entry> entries_;
};

namespace registry_detail {
template <typename Scalar>
struct double_only {
  static constexpr bool value = false;
};
}  // namespace registry_detail

/// Adds the four adaptive controllers of Chapters 3-4 (ar_lqr_finite,
/// ar_lqr_infinite, lyapunov_switching, policy_iteration). double only.
template <typename Scalar>
void register_adaptive_controllers(ControllerRegistry<Scalar>&) {
  static_assert(registry_detail::double_only<Scalar>::value,
                "adastab: the built-in controller factories are compiled for double only");
}
template <>
void register_adaptive_controllers<double>(ControllerRegistry<double>& r);

/// Adds the comparators of the thesis (lqr, lqg, hinf, passive,
/// optimal_passive, clipped_lqr, skyhook, open_loop_optimal). double only.
template <typename Scalar>
void register_baselines(ControllerRegistry<Scalar>&) {
  static_assert(registry_detail::double_only<Scalar>::value,
                "adastab: the built-in controller factories are compiled for double only");
}
template <>
void register_baselines<double>(ControllerRegistry<double>& r);

/// A registry holding every built-in controller (both of the above). double only.
template <typename Scalar>
ControllerRegistry<Scalar> default_registry() {
  static_assert(registry_detail::double_only<Scalar>::value,
                "adastab: the built-in controller factories are compiled for double only");
  return {};
}
template <>
ControllerRegistry<double> default_registry<double>();

}  // namespace adastab

#include "adastab/registry/registry_impl.hpp"  // bodies: other Scalar types instantiate implicitly
namespace adastab { extern template class ControllerRegistry<double>; }
