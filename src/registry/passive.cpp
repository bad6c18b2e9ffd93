// The registry's "passive" factory (registry/factories.hpp).
#include <memory>

#include "adastab/baseline/passive.hpp"
#include "factory_support.hpp"

namespace adastab {
namespace registry {

ControllerPtr make_passive(const ControlProblem<double>& p) {
  namespace rg = detail;
  rg::require_semi_active(p, "passive");
  auto o = rg::options<baseline::PassiveOptions<double>>(p, "passive", "baseline::PassiveOptions<double>");
  o.parameter_size = rg::semi_active_parameter_size(p);
  const auto u0 = p.u0.size() > 0 ? p.u0 : p.u_max;  // empty: maximal damping
  return std::make_unique<baseline::Passive<double>>(p.A, p.bilinear, rg::disturbance_input(p), p.u_min, p.u_max, u0,
                                                     o);
}

}  // namespace registry
}  // namespace adastab
