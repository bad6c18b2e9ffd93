// The registry's "optimal_passive" factory (registry/factories.hpp).
#include <memory>

#include "adastab/baseline/optimal_passive.hpp"
#include "adastab/baseline/passive.hpp"
#include "factory_support.hpp"

namespace adastab {
namespace registry {

ControllerPtr make_optimal_passive(const ControlProblem<double>& p) {
  namespace rg = detail;
  rg::require_semi_active(p, "optimal_passive");
  const auto opt = rg::options<baseline::OptimalPassiveOptions<double>>(p, "optimal_passive",
                                                                        "baseline::OptimalPassiveOptions<double>");
  const auto Bz = rg::disturbance_input(p);
  const auto best = baseline::optimal_passive(p.A, p.bilinear, Bz, p.u_min, p.u_max, p.Q, opt);
  baseline::PassiveOptions<double> o;
  o.parameter_size = rg::semi_active_parameter_size(p);
  return std::make_unique<baseline::Passive<double>>(p.A, p.bilinear, Bz, p.u_min, p.u_max, best, o);
}

}  // namespace registry
}  // namespace adastab
