#pragma once
// The bodies of the cost integrals and the thesis' metric weights (metrics.hpp).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "adastab/simulate/metrics.hpp"

namespace adastab {
namespace simulate {

namespace metrics_detail {
template <typename Scalar>
std::string fmt(Scalar v) {
  std::ostringstream s;
  s.precision(10);
  s << static_cast<long double>(v);
  return s.str();
}
}  // namespace metrics_detail

template <typename Scalar>
CostSummary<Scalar> cost_at(const SimulationResult<Scalar>& r, Scalar t) {
  const Recorder<Scalar>& rec = r.record;
  if (rec.empty()) throw InvalidArgument("result", "has an empty record");
  const auto times = rec.time();
  const Scalar spacing = rec.size() > 1 ? times(1) - times(0) : Scalar(1);
  const Scalar tol = Scalar(1e-6) * spacing;
  CostSummary<Scalar> c;
  c.t_begin = times(0);
  c.t_end = t;
  for (const EventRecord<Scalar>& e : r.events)
    if (std::abs(e.time - t) <= tol) {
      c.J_x = e.state_cost, c.E_u = e.input_cost, c.J = c.J_x + c.E_u;
      return c;
    }
  const Scalar* b = times.data();
  const Scalar* e = b + times.size();
  const Scalar* it = std::lower_bound(b, e, t - tol);
  if (it == e || std::abs(*it - t) > tol)
    throw InvalidArgument("t", "= " + metrics_detail::fmt(t) +
                                   " is neither a recorded sampling instant nor an event time (record: [" +
                                   metrics_detail::fmt(times(0)) + ", " +
                                   metrics_detail::fmt(times(times.size() - 1)) + "])");
  const Eigen::Index k = it - b;
  c.J_x = rec.state_cost()(k), c.E_u = rec.input_cost()(k), c.J = c.J_x + c.E_u;
  return c;
}

template <typename Scalar>
CostSummary<Scalar> cost_between(const SimulationResult<Scalar>& r, Scalar t0, Scalar t1) {
  if (!(t0 <= t1)) throw InvalidArgument("t0", "must be <= t1");
  const CostSummary<Scalar> a = cost_at(r, t0), b = cost_at(r, t1);
  CostSummary<Scalar> c;
  c.t_begin = t0, c.t_end = t1;
  c.J_x = b.J_x - a.J_x, c.E_u = b.E_u - a.E_u, c.J = c.J_x + c.E_u;
  return c;
}

template <typename Scalar>
CostSummary<Scalar> total_cost(const SimulationResult<Scalar>& r) {
  const Recorder<Scalar>& rec = r.record;
  if (rec.empty()) throw InvalidArgument("result", "has an empty record");
  const Eigen::Index k = rec.size() - 1;
  CostSummary<Scalar> c;
  c.t_begin = rec.time()(0), c.t_end = rec.time()(k);
  c.J_x = rec.state_cost()(k), c.E_u = rec.input_cost()(k), c.J = c.J_x + c.E_u;
  return c;
}

template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> motor_energy_weight(Scalar R_DC) {
  require_positive("R_DC", R_DC);
  return Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>::Constant(1, 1, Scalar(1) / R_DC);
}

template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> beam_state_weight(Eigen::Index n_modes, Scalar L) {
  if (n_modes < 1) throw InvalidArgument("n_modes", "must be >= 1");
  require_positive("L", L);
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> Q =
      Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>::Zero(2 * n_modes, 2 * n_modes);
  Q.topLeftCorner(n_modes, n_modes).diagonal().setConstant(Scalar(2) / L);
  return Q;
}

}  // namespace simulate
}  // namespace adastab
