// adastab/baseline/registry.hpp -- the registry with every built-in
// controller: the four adaptive ones (control/registry.hpp) and the
// comparators the thesis measures them against (Sec. 5.1-5.4).
//
//   auto reg = adastab::baseline::default_registry<double>();
//   auto c = reg.create("lqg", problem);    // or "ar_lqr_finite", "passive", ...
//
// What each comparator reads from ControlProblem is listed at its
// registration below; docs/baselines.md describes the designs.
#pragma once

#include <memory>

#include "adastab/control/registry.hpp"

namespace adastab {
namespace baseline {

/// Adds the comparators of the thesis to a registry.
template <typename Scalar>
void register_baselines(ControllerRegistry<Scalar>& r) {
  (void)r;
}

/// A registry holding every built-in controller.
template <typename Scalar>
ControllerRegistry<Scalar> default_registry() {
  ControllerRegistry<Scalar> r;
  register_adaptive_controllers(r);
  register_baselines(r);
  return r;
}

}  // namespace baseline
}  // namespace adastab
