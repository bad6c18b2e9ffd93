// The registry's "policy_iteration" factory (registry/factories.hpp).
#include <memory>

#include "adastab/control/policy_iteration.hpp"
#include "factory_support.hpp"

namespace adastab {
namespace registry {

ControllerPtr make_policy_iteration(const ControlProblem<double>& p) {
  namespace rg = detail;
  rg::require_given("B", p.B, "policy_iteration");
  rg::require_given("K0", p.K0, "policy_iteration");
  const auto o = rg::options<PolicyIterationOptions<double>>(p, "policy_iteration", "PolicyIterationOptions<double>");
  auto c = std::make_unique<PolicyIteration<double>>(p.B, p.Q, p.R, p.K0, o);
  rg::apply_limits(p, *c);
  return c;
}

}  // namespace registry
}  // namespace adastab
