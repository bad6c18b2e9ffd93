// The registry's "lqg" factory (registry/factories.hpp).
#include <memory>

#include "adastab/baseline/lqg.hpp"
#include "adastab/discretize/zoh.hpp"
#include "adastab/estimate/kalman.hpp"
#include "factory_support.hpp"

namespace adastab {
namespace registry {

ControllerPtr make_lqg(const ControlProblem<double>& p) {
  namespace rg = detail;
  rg::require_given("A", p.A, "lqg");
  rg::require_given("B", p.B, "lqg");
  rg::require_given("C", p.C, "lqg");
  rg::require_given("W", p.W, "lqg");
  rg::require_given("V", p.V, "lqg");
  rg::require_sampling(p.h, "lqg");
  auto o = rg::options<baseline::LqgOptions<double>>(p, "lqg", "baseline::LqgOptions<double>");
  const auto Bz = rg::disturbance_input(p);
  // The plant and the cost sampled exactly; G, W, V describe the sampled model (Eqs. (5.46)-(5.48)).
  const auto plant = discretize::zoh(p.A, p.B, Bz, p.h);
  const auto cost = p.N.size() > 0 ? discretize::zoh_cost(p.A, p.B, p.Q, p.R, p.N, p.h)
                                   : discretize::zoh_cost(p.A, p.B, p.Q, p.R, p.h);
  estimate::KalmanModel<double> m;
  m.Ad = plant.Ad;
  m.Bd = plant.Bd;
  m.Bzd = plant.Bzd;
  m.C = p.C;
  m.D = p.D;
  m.Dz = p.Dz;
  m.G = p.G;
  m.W = p.W;
  m.V = p.V;
  o.kalman.delay = p.measurement_delay ? estimate::MeasurementDelay::OneSample : estimate::MeasurementDelay::None;
  o.lqr.N = cost.Nd;
  auto c = std::make_unique<baseline::Lqg<double>>(m, cost.Qd, cost.Rd, o);
  rg::apply_limits(p, *c);
  return c;
}

}  // namespace registry
}  // namespace adastab
