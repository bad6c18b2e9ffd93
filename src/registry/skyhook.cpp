// The registry's "skyhook" factory (registry/factories.hpp).
#include <memory>

#include "adastab/baseline/skyhook.hpp"
#include "factory_support.hpp"

namespace adastab {
namespace registry {

ControllerPtr make_skyhook(const ControlProblem<double>& p) {
  namespace rg = detail;
  rg::require_semi_active(p, "skyhook");
  rg::require_given("S_abs", p.S_abs, "skyhook");
  rg::require_given("S_rel", p.S_rel, "skyhook");
  auto o = rg::options<baseline::SkyhookOptions<double>>(p, "skyhook", "baseline::SkyhookOptions<double>");
  o.parameter_size = rg::semi_active_parameter_size(p);
  return std::make_unique<baseline::Skyhook<double>>(p.A, p.bilinear, rg::disturbance_input(p), p.u_min, p.u_max,
                                                     p.S_abs, p.S_rel, o);
}

}  // namespace registry
}  // namespace adastab
