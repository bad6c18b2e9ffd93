// adastab/plants/building20_criteria.hpp -- the performance criteria of the
// 20-storey building study (thesis Sec. 5.2): J1-J8 of Table 5.7, J_x(T) of
// Eq. (5.58), the control effort ||u||_2 and the actuator peak force against
// the 897 kN capacity; the thesis' Tables 5.6 and 5.8-5.11 as data.
//
// Definitions (Table 5.7, Remark 5.1; docs/interpretations.md#building-reference-model: NOT normalised by
// an uncontrolled response; l_i = the storey height below floor i)
// ------------------------------------------------------------------------
//  q_i floor displacement relative to the ground, d_i = q_i - q_{i-1} (q_0 = 0)
//  the drift, a_i the floor acceleration, m_i the floor masses of the RM
//  (Remark 5.1: "the actual masses of the levels of the RM model", not the
//  identified ones: plants::rm_floor_masses), ||s|| = sqrt(int_0^T s^2 dt):
//      J1 = max_{t,i} |q_i|            J5 = max_i ||q_i||
//      J2 = max_{t,i} |d_i| / l_i      J6 = max_i ||d_i|| / l_i
//      J3 = max_{t,i} |a_i|            J7 = max_i ||a_i||
//      J4 = max_t |sum_i m_i a_i|      J8 = ||sum_i m_i a_i||
//      J_x(T) = int_0^T x'Q x dt, Q of (5.49)                          (5.58)
//      effort = ||u||_2 = sqrt(int_0^T u'u dt) (Figs. 5.33-5.36 show ||u||_2^2).
//  a_i is the ABSOLUTE acceleration by default (what the floor accelerometers
//  measure; sum m_i a_i is then the physical base shear). The thesis author's
//  code (data/benchmark20/README.md Sec. 2, evalCrit.m) used the relative
//  acceleration and divided every storey's ||d_i|| by the first storey height
//  in J6; AccelerationKind::Relative gives the former, the latter (a slip) is
//  not reproduced: J6 follows Table 5.7.
//  Sampled evaluation: maxima over the recorded instants; the L2 norms by the
//  trapezoidal rule over the samples (exact for piecewise-linear signals);
//  the effort exactly for the held control (sum of h_k u_k'u_k, the last
//  row's control is never applied); J_x from the run's exact cumulative
//  integral when given (the engine's state_cost with Q = Q(5.49)), else by
//  the trapezoidal rule on the states.
//  normalised(): every value divided by the reference's (the adaptive
//  controller's, Tables 5.8-5.11) and "Avg." = the mean of the nine ratios
//  J1..J8, J_x (this reproduces the printed Avg. of Tables 5.10, 5.11 and of
//  the H-infinity column of Table 5.9; the Kobe column pair and Table 5.9's
//  LQG Avg. do not equal the mean of their own rows -- kept as printed).
//
// @throws adastab::DimensionError, adastab::InvalidArgument for inconsistent
//         sizes, fewer than 2 samples, non-increasing time, non-finite data,
//         non-positive storey heights or negative masses, a zero reference.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <string>

#include "adastab/simulate/recorder.hpp"

namespace adastab {
namespace plants {

enum class AccelerationKind { Absolute, Relative };

/// Sampled responses of one run (rows = instants t_k, columns = floors).
struct Building20Response {
  Eigen::VectorXd time;            ///< t_k, strictly increasing
  Eigen::MatrixXd displacement;    ///< q_i(t_k) relative to the ground [m]
  Eigen::MatrixXd acceleration;    ///< a_i(t_k) [m/s^2] (absolute unless stated)
  Eigen::MatrixXd control;         ///< u(t_k), held on [t_k, t_{k+1}) (empty: effort 0)
  Eigen::MatrixXd actuator_force;  ///< f_a(t_k) per actuator [N] (empty: not reported)
  Eigen::VectorXd energy;          ///< J_x(t_k) cumulative (empty: from `states` and Q)
  Eigen::MatrixXd states;          ///< x(t_k) (only needed when energy is empty)
};

/// Floor data of the criteria.
struct Building20CriteriaData {
  Eigen::VectorXd storey_heights;  ///< l_i [m]
  Eigen::VectorXd floor_masses;    ///< m_i [kg] (RM masses, Remark 5.1)
  Eigen::MatrixXd Q;               ///< (5.49), only when the response has no energy column
  double actuator_capacity = 897.0e3;  ///< [N]
};

struct Building20Criteria {
  std::array<double, 8> J{};        ///< J1..J8
  double J_x = 0.0;                 ///< J_x(T)
  double effort = 0.0;              ///< ||u||_2 = sqrt(int u'u dt)
  double peak_actuator_force = 0.0; ///< max |f_a| [N] (0 when not recorded)
  double actuator_capacity = 0.0;   ///< [N]
  bool within_capacity() const noexcept { return peak_actuator_force <= actuator_capacity; }
  /// J1..J8, J_x.
  Eigen::Matrix<double, 9, 1> values() const;
};

/// J1..J8, J_x, effort, peak force (see the header comment).
/// @throws DimensionError, InvalidArgument.
Building20Criteria building20_criteria(const Building20Response& r, const Building20CriteriaData& data);

/// The response of a building run from the engine's record: states
/// x = [q; q'; f_a / force_unit] (3 nf; force_unit as the model's, MN by default), outputs = absolute floor accelerations (nf),
/// disturbance = x_g'', inputs = u, state_cost = J_x (plants/building20.hpp
/// layout). kind = Relative subtracts x_g'' from the accelerations.
/// @throws DimensionError (a record of another layout), InvalidArgument (empty).
template <typename Scalar>
Building20Response building20_response(const simulate::Recorder<Scalar>& rec,
                                       AccelerationKind kind = AccelerationKind::Absolute,
                                       double force_unit = 1.0e6);

/// Ratios to a reference run (Tables 5.8-5.11: reference = adaptive).
struct NormalisedCriteria {
  Eigen::Matrix<double, 9, 1> ratio;  ///< J1..J8, J_x over the reference's
  double average = 0.0;               ///< mean of the nine ("Avg.")
  double effort_squared_ratio = 0.0;  ///< ||u||^2 / ||u_ref||^2 (Figs. 5.33-5.36 (b))
};

/// @throws InvalidArgument (a zero or non-finite reference value).
NormalisedCriteria normalised(const Building20Criteria& c, const Building20Criteria& reference);

/// One of the thesis' Tables 5.8-5.11: rows J1..J8, J_x(T), Avg.; columns
/// adaptive, LQG, H-infinity (normalised to the adaptive controller).
struct ThesisCriteriaTable {
  const char* scenario;  ///< "kobe", "el_centro", "sine", "polyharmonic"
  const char* table;     ///< "5.8" ...
  double final_time;     ///< T_f [s] (Table 5.6)
  double R_lqg;          ///< R_LQG / I (Table 5.6)
  double R_hinf;         ///< R_Hinf / I (Table 5.6)
  std::array<std::array<double, 3>, 10> value;  ///< [row][adaptive, LQG, Hinf]
};

/// Tables 5.6 and 5.8-5.11 as printed.
const std::array<ThesisCriteriaTable, 4>& thesis_criteria_tables();

/// Row labels of the thesis tables.
const std::array<const char*, 10>& thesis_criteria_rows();

/// The table of a scenario name. @throws InvalidArgument (unknown name).
const ThesisCriteriaTable& thesis_criteria_table(const std::string& scenario);

}  // namespace plants
}  // namespace adastab

#include "adastab/plants/building20_criteria_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace plants {
extern template Building20Response building20_response<double>(const simulate::Recorder<double>&, AccelerationKind,
                                                               double);
}  // namespace plants
}  // namespace adastab
