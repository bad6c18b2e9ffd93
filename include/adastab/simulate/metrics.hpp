// adastab/simulate/metrics.hpp -- the performance integrals of a simulated
// trajectory, and the thesis' named metrics.
//
// What is computed
// ----------------
// The loop accumulates, from the plant's advance() (simulate/plant.hpp),
//     J_x(t) = int_{t_0}^{t} x'(s) Q x(s) ds,
//     E_u(t) = int_{t_0}^{t} (u(s) + u_off)' R (u(s) + u_off) ds,
// as EXACT integrals of the simulated continuous trajectory, not sums of
// samples: for a LinearPlant each sample's contribution is xi' W xi with W
// the Van Loan integral of the step (linear_plant.hpp; exact up to roundoff);
// for a NonlinearPlant it is a state of the CVODE integration (error of the
// order of its tolerances); u is held, so E_u is exact for every plant. The
// cumulative curves are the record's state_cost() / input_cost() columns at
// the sampling instants; event times carry their own cumulative values
// (SimulationResult::events), so costs over [0, Ts] and [Ts, T_end] are exact
// also when Ts is not a sampling instant.
//
// The thesis' metrics (weights passed as LoopOptions::Q, R, u_offset)
// ------------------------------------------------------------------
//  (5.26) drill string  J_x(t) = int eps' Q eps, Q of Eq. (5.28), plant in the
//                       error coordinates eps of Eq. (5.21)         -> J_x
//  (5.27) drill string  E_u = int u^2 / R_DC with u the motor voltage: R =
//                       motor_energy_weight(R_DC); when the plant's input is
//                       the error voltage u_eps, u_offset = u_d (u = u_d + u_eps) -> E_u
//  (5.58) building      J_x(t) = int x'Q x, Q of Eq. (5.49)           -> J_x
//  (5.61)/(5.78) beam   J = int x'Q x, Q = beam_state_weight(n, L) (Eq. (5.79)),
//                       R = 0                                         -> J_x
//  (5.100) oscillators  J = int x'Q x + u'R u, Q = I, R = 1           -> J = J_x + E_u,
//                       J_before = cost_between(r, 0, Ts).J, J_after = cost_between(r, Ts, T_end).J
//
// @throws adastab::InvalidArgument a time that is neither a recorded sampling
//                                  instant nor an event time; t0 > t1;
//                                  an empty record.
#pragma once

#include <Eigen/Dense>
#include <string>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/simulate/loop.hpp"

namespace adastab {
namespace simulate {

/// Integrals over [t_begin, t_end].
template <typename Scalar>
struct CostSummary {
  Scalar t_begin = Scalar(0);
  Scalar t_end = Scalar(0);
  Scalar J_x = Scalar(0);  ///< int x'Q x dt
  Scalar E_u = Scalar(0);  ///< int (u + u_off)' R (u + u_off) dt
  Scalar J = Scalar(0);    ///< J_x + E_u
};

namespace metrics_detail {
/// v with 10 significant digits, for messages.
template <typename Scalar>
std::string fmt(Scalar v);
}  // namespace metrics_detail

/// Cumulative integrals from the first recorded instant to t; t must be a
/// recorded sampling instant or an applied event's time (relative tolerance
/// 1e-6 of the first sample spacing). @throws InvalidArgument.
template <typename Scalar>
CostSummary<Scalar> cost_at(const SimulationResult<Scalar>& r, Scalar t);

/// Integrals over [t0, t1] (both recorded instants or event times).
/// @throws InvalidArgument.
template <typename Scalar>
CostSummary<Scalar> cost_between(const SimulationResult<Scalar>& r, Scalar t0, Scalar t1);

/// Integrals over the whole record (to stop_time, also for a stopped run).
/// @throws InvalidArgument (empty record).
template <typename Scalar>
CostSummary<Scalar> total_cost(const SimulationResult<Scalar>& r);

/// R = [1 / R_DC] of Eq. (5.27): E_u = int u^2 / R_DC. @throws InvalidArgument.
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> motor_energy_weight(Scalar R_DC);

/// Q = (2 / L) blkdiag(I_n, 0_n) of Eq. (5.79) for the beam's modal state
/// [V_1..V_n, V_1'..V_n']. @throws InvalidArgument (n < 1, L <= 0).
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> beam_state_weight(Eigen::Index n_modes, Scalar L);

}  // namespace simulate
}  // namespace adastab

#include "adastab/simulate/metrics_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace simulate {
namespace metrics_detail {
extern template std::string fmt<double>(double);
}  // namespace metrics_detail
extern template CostSummary<double> cost_at<double>(const SimulationResult<double>&, double);
extern template CostSummary<double> cost_between<double>(const SimulationResult<double>&, double, double);
extern template CostSummary<double> total_cost<double>(const SimulationResult<double>&);
extern template Eigen::MatrixXd motor_energy_weight<double>(double);
extern template Eigen::MatrixXd beam_state_weight<double>(Eigen::Index, double);
}  // namespace simulate
}  // namespace adastab
