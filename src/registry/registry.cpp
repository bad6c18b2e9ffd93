// The registry component's own code: the explicit double instantiation of
// ControllerRegistry, default_registry() and the register_* functions (name,
// factory, description of every built-in controller; the factories are one
// file each in this folder), and the checks the factories share.
#include "adastab/registry/registry.hpp"

#include <cmath>
#include <string>

#include "adastab/identify/parametric.hpp"
#include "adastab/registry/factories.hpp"
#include "factory_support.hpp"

namespace adastab {

template class ControllerRegistry<double>;

template <>
void register_adaptive_controllers<double>(ControllerRegistry<double>& r) {
  r.add("ar_lqr_finite", registry::make_ar_lqr_finite,
        "finite-horizon LQR with AR disturbance identification (Sec. 3.2, Alg. 3.3)");
  r.add("ar_lqr_infinite", registry::make_ar_lqr_infinite,
        "infinite-horizon alpha-shift LQR with AR disturbance identification (Sec. 3.3, Alg. 3.4)");
  r.add("lyapunov_switching", registry::make_lyapunov_switching,
        "semi-active Lyapunov switching with a parametric disturbance model (Sec. 3.4, Alg. 3.5)");
  r.add("policy_iteration", registry::make_policy_iteration,
        "continuous-time policy iteration from measured costs (Sec. 4.1, Alg. 4.1)");
}

template <>
void register_baselines<double>(ControllerRegistry<double>& r) {
  r.add("lqr", registry::make_lqr,
        "LQR of the sampled plant (exact sampled cost, DARE), or finite horizon (Sec. 5.4 comparator)");
  r.add("lqg", registry::make_lqg, "LQG: steady-state Kalman filter + LQR of the sampled plant (Sec. 5.1-5.2, Alg. 5.1)");
  r.add("hinf", registry::make_hinf,
        "output-feedback H-infinity regulator (two Riccati equations, gamma bisection), run sampled (Eqs. "
        "(5.52)-(5.56))");
  r.add("passive", registry::make_passive,
        "constant semi-active control u0 (Sec. 5.3, comparative control 1: u0 = 1, maximal damping)");
  r.add("optimal_passive", registry::make_optimal_passive, "optimal constant semi-active control, Eqs. (3.88)-(3.96)");
  r.add("clipped_lqr", registry::make_clipped_lqr, "clipped-optimal semi-active control (Dyke et al. 1996)");
  r.add("skyhook", registry::make_skyhook, "skyhook semi-active damping (Karnopp 1974)");
  r.add("open_loop_optimal", registry::make_open_loop_optimal,
        "open-loop optimal control with the disturbance known in advance (Sec. 5.3, comparative control 2)");
}

template <>
ControllerRegistry<double> default_registry<double>() {
  ControllerRegistry<double> r;
  register_adaptive_controllers(r);
  register_baselines(r);
  return r;
}

namespace registry {
namespace detail {

void require_given(const char* field, const Eigen::MatrixXd& M, const char* controller) {
  if (M.size() == 0)
    throw InvalidArgument(std::string("problem.") + field,
                          std::string("must be given for controller '") + controller + "'");
}

void require_given(const char* field, const Eigen::VectorXd& v, const char* controller) {
  if (v.size() == 0)
    throw InvalidArgument(std::string("problem.") + field,
                          std::string("must be given for controller '") + controller + "'");
}

void require_sampling(double h, const char* controller) {
  if (!(h > 0.0) || !std::isfinite(h))
    throw InvalidArgument("problem.h", std::string("must be finite and > 0 for controller '") + controller + "'");
}

Eigen::MatrixXd disturbance_input(const Problem& p) {
  return p.Bz.size() > 0 ? p.Bz : Eigen::MatrixXd::Zero(p.A.rows(), 0);
}

void apply_limits(const Problem& p, AdaptiveController<double>& c) {
  if (p.u_min.size() > 0 || p.u_max.size() > 0) {
    require_given("u_min", p.u_min, c.name());
    require_given("u_max", p.u_max, c.name());
    c.set_saturation(p.u_min, p.u_max);
  }
}

Eigen::Index semi_active_parameter_size(const Problem& p) {
  return p.disturbance_model ? p.disturbance_model->parameter_count() : 0;
}

void require_semi_active(const Problem& p, const char* controller) {
  require_given("A", p.A, controller);
  if (p.bilinear.empty())
    throw InvalidArgument("problem.bilinear",
                          std::string("must hold the semi-active matrices B_j for '") + controller + "'");
  require_given("u_min", p.u_min, controller);
  require_given("u_max", p.u_max, controller);
}

}  // namespace detail
}  // namespace registry
}  // namespace adastab
