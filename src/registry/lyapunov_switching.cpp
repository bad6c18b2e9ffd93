// The registry's "lyapunov_switching" factory (registry/factories.hpp).
#include <memory>

#include "adastab/control/lyapunov_switching.hpp"
#include "factory_support.hpp"

namespace adastab {
namespace registry {

ControllerPtr make_lyapunov_switching(const ControlProblem<double>& p) {
  namespace rg = detail;
  rg::require_given("A", p.A, "lyapunov_switching");
  if (p.bilinear.empty())
    throw InvalidArgument("problem.bilinear", "must hold the semi-active matrices B_j for 'lyapunov_switching'");
  rg::require_given("u_min", p.u_min, "lyapunov_switching");
  rg::require_given("u_max", p.u_max, "lyapunov_switching");
  rg::require_given("u0", p.u0, "lyapunov_switching");
  const auto o = rg::options<LyapunovSwitchingOptions<double>>(p, "lyapunov_switching", "LyapunovSwitchingOptions<double>");
  const auto Bz = rg::disturbance_input(p);
  return std::make_unique<LyapunovSwitching<double>>(p.A, p.bilinear, Bz, p.u_min, p.u_max, p.Q, p.u0,
                                                     p.disturbance_model, o);
}

}  // namespace registry
}  // namespace adastab
