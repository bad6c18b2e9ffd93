// The registry's "ar_lqr_infinite" factory (registry/factories.hpp).
#include <memory>

#include "adastab/control/ar_lqr_infinite.hpp"
#include "factory_support.hpp"

namespace adastab {
namespace registry {

ControllerPtr make_ar_lqr_infinite(const ControlProblem<double>& p) {
  namespace rg = detail;
  rg::require_given("A", p.A, "ar_lqr_infinite");
  rg::require_given("B", p.B, "ar_lqr_infinite");
  rg::require_given("Bz", p.Bz, "ar_lqr_infinite");
  rg::require_sampling(p.h, "ar_lqr_infinite");
  const auto o =
      rg::options<control::ArLqrInfiniteOptions<double>>(p, "ar_lqr_infinite", "control::ArLqrInfiniteOptions<double>");
  auto c = std::make_unique<control::ArLqrInfinite<double>>(p.A, p.B, p.Bz, p.h, p.Q, p.R, o);
  rg::apply_limits(p, *c);
  return c;
}

}  // namespace registry
}  // namespace adastab
