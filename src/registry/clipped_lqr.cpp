// The registry's "clipped_lqr" factory (registry/factories.hpp).
#include <memory>

#include "adastab/baseline/clipped_lqr.hpp"
#include "factory_support.hpp"

namespace adastab {
namespace registry {

ControllerPtr make_clipped_lqr(const ControlProblem<double>& p) {
  namespace rg = detail;
  rg::require_semi_active(p, "clipped_lqr");
  auto o = rg::options<baseline::ClippedLqrOptions<double>>(p, "clipped_lqr", "baseline::ClippedLqrOptions<double>");
  o.parameter_size = rg::semi_active_parameter_size(p);
  return std::make_unique<baseline::ClippedLqr<double>>(p.A, p.bilinear, rg::disturbance_input(p), p.u_min, p.u_max,
                                                        p.Q, p.R, o);
}

}  // namespace registry
}  // namespace adastab
