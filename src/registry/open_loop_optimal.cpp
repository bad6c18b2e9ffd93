// The registry's "open_loop_optimal" factory (registry/factories.hpp).
#include <memory>

#include "adastab/baseline/open_loop_optimal.hpp"
#include "factory_support.hpp"

namespace adastab {
namespace registry {

ControllerPtr make_open_loop_optimal(const ControlProblem<double>& p) {
  namespace rg = detail;
  rg::require_given("A", p.A, "open_loop_optimal");
  rg::require_given("x0", p.x0, "open_loop_optimal");
  rg::require_given("disturbance_trajectory", p.disturbance_trajectory, "open_loop_optimal");
  rg::require_sampling(p.h, "open_loop_optimal");
  const auto o = rg::options<baseline::OpenLoopOptions>(p, "open_loop_optimal", "baseline::OpenLoopOptions");
  baseline::OpenLoopProblem<double> pb;
  pb.plant.A = p.A;
  pb.plant.B = p.bilinear;
  pb.plant.B_u = p.B.size() > 0 ? p.B : Eigen::MatrixXd::Zero(p.A.rows(), 0);
  pb.plant.B_z = rg::disturbance_input(p);
  pb.Q = p.Q;
  pb.R = p.R;
  pb.x0 = p.x0;
  pb.h = p.h;
  pb.intervals = p.disturbance_trajectory.cols();
  pb.disturbance = p.disturbance_trajectory;
  pb.u_lower = p.u_min;
  pb.u_upper = p.u_max;
  const auto res = baseline::solve_open_loop_optimal(pb, o);
  return std::make_unique<baseline::OpenLoopOptimal<double>>(res.u, p.h, p.A.rows(), 0,
                                                             rg::semi_active_parameter_size(p));
}

}  // namespace registry
}  // namespace adastab
