// The registry's "lqr" factory (registry/factories.hpp).
#include <memory>

#include "adastab/baseline/lqr.hpp"
#include "factory_support.hpp"

namespace adastab {
namespace registry {

ControllerPtr make_lqr(const ControlProblem<double>& p) {
  namespace rg = detail;
  rg::require_given("A", p.A, "lqr");
  rg::require_given("B", p.B, "lqr");
  rg::require_sampling(p.h, "lqr");
  auto o = rg::options<baseline::LqrOptions<double>>(p, "lqr", "baseline::LqrOptions<double>");
  if (p.N.size() > 0) o.N = p.N;
  o.disturbance_size = p.Bz.cols();
  if (o.horizon != baseline::LqrHorizon::Infinite && o.horizon_steps == 0) o.horizon_steps = p.horizon;
  auto c = std::make_unique<baseline::Lqr<double>>(p.A, p.B, p.Q, p.R, p.h, o);
  rg::apply_limits(p, *c);
  return c;
}

}  // namespace registry
}  // namespace adastab
