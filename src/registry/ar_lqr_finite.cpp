// The registry's "ar_lqr_finite" factory (registry/factories.hpp).
#include <memory>

#include "adastab/control/ar_lqr_finite.hpp"
#include "factory_support.hpp"

namespace adastab {
namespace registry {

ControllerPtr make_ar_lqr_finite(const ControlProblem<double>& p) {
  namespace rg = detail;
  rg::require_given("A", p.A, "ar_lqr_finite");
  rg::require_given("B", p.B, "ar_lqr_finite");
  rg::require_given("Bz", p.Bz, "ar_lqr_finite");
  rg::require_sampling(p.h, "ar_lqr_finite");
  auto o = rg::options<control::ArLqrFiniteOptions<double>>(p, "ar_lqr_finite", "control::ArLqrFiniteOptions<double>");
  o.horizon = p.horizon;
  auto c = std::make_unique<control::ArLqrFinite<double>>(p.A, p.B, p.Bz, p.h, p.Q, p.R, o);
  rg::apply_limits(p, *c);
  return c;
}

}  // namespace registry
}  // namespace adastab
