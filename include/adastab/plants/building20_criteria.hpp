// adastab/plants/building20_criteria.hpp -- the performance criteria of the
// 20-storey building study (thesis Sec. 5.2): J1-J8 of Table 5.7, J_x(T) of
// Eq. (5.58), the control effort ||u||_2 and the actuator peak force against
// the 897 kN capacity; the thesis' Tables 5.6 and 5.8-5.11 as data.
//
// Definitions (Table 5.7, Remark 5.1; thesis-notes item 16: NOT normalised by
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
#include <cmath>
#include <string>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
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
  Eigen::Matrix<double, 9, 1> values() const {
    Eigen::Matrix<double, 9, 1> v;
    for (int i = 0; i < 8; ++i) v(i) = J[std::size_t(i)];
    v(8) = J_x;
    return v;
  }
};

namespace criteria_detail {
inline double trapezoid(const Eigen::VectorXd& t, const Eigen::VectorXd& s2) {
  double I = 0.0;
  for (Eigen::Index k = 0; k + 1 < t.size(); ++k) I += 0.5 * (t(k + 1) - t(k)) * (s2(k) + s2(k + 1));
  return I;
}
}  // namespace criteria_detail

/// J1..J8, J_x, effort, peak force (see the header comment).
/// @throws DimensionError, InvalidArgument.
inline Building20Criteria building20_criteria(const Building20Response& r, const Building20CriteriaData& data) {
  const Eigen::Index N = r.time.size(), nf = r.displacement.cols();
  if (N < 2) throw InvalidArgument("response.time", "needs at least 2 samples");
  require_finite("response.time", r.time);
  for (Eigen::Index k = 1; k < N; ++k)
    if (!(r.time(k) > r.time(k - 1))) throw InvalidArgument("response.time", "must be strictly increasing");
  if (nf < 1) throw DimensionError("response.displacement", "must have at least one floor column");
  require_size("response.displacement", r.displacement, N, nf);
  require_size("response.acceleration", r.acceleration, N, nf);
  require_finite("response.displacement", r.displacement);
  require_finite("response.acceleration", r.acceleration);
  require_size("data.storey_heights", data.storey_heights, nf, 1);
  require_size("data.floor_masses", data.floor_masses, nf, 1);
  require_finite("data.storey_heights", data.storey_heights);
  require_finite("data.floor_masses", data.floor_masses);
  if ((data.storey_heights.array() <= 0).any()) throw InvalidArgument("data.storey_heights", "must be > 0");
  if ((data.floor_masses.array() < 0).any()) throw InvalidArgument("data.floor_masses", "must be >= 0");
  if (!(data.actuator_capacity > 0)) throw InvalidArgument("data.actuator_capacity", "must be > 0");

  Eigen::MatrixXd drift = r.displacement;
  for (Eigen::Index i = nf - 1; i > 0; --i) drift.col(i) -= r.displacement.col(i - 1);
  const Eigen::MatrixXd drift_ratio = drift * data.storey_heights.cwiseInverse().asDiagonal();
  const Eigen::VectorXd shear = r.acceleration * data.floor_masses;

  Building20Criteria c;
  c.J[0] = r.displacement.cwiseAbs().maxCoeff();
  c.J[1] = drift_ratio.cwiseAbs().maxCoeff();
  c.J[2] = r.acceleration.cwiseAbs().maxCoeff();
  c.J[3] = shear.cwiseAbs().maxCoeff();
  using criteria_detail::trapezoid;
  double j5 = 0, j6 = 0, j7 = 0;
  for (Eigen::Index i = 0; i < nf; ++i) {
    j5 = std::max(j5, std::sqrt(trapezoid(r.time, r.displacement.col(i).array().square().matrix())));
    j6 = std::max(j6, std::sqrt(trapezoid(r.time, drift.col(i).array().square().matrix())) / data.storey_heights(i));
    j7 = std::max(j7, std::sqrt(trapezoid(r.time, r.acceleration.col(i).array().square().matrix())));
  }
  c.J[4] = j5, c.J[5] = j6, c.J[6] = j7;
  c.J[7] = std::sqrt(trapezoid(r.time, shear.array().square().matrix()));

  if (r.energy.size() != 0) {
    require_size("response.energy", r.energy, N, 1);
    require_finite("response.energy", r.energy);
    c.J_x = r.energy(N - 1) - r.energy(0);
  } else {
    if (r.states.size() == 0 || data.Q.size() == 0)
      throw InvalidArgument("response.energy", "is empty: give the cumulative J_x or the states and data.Q");
    require_size("response.states", r.states, N, data.Q.rows());
    require_size("data.Q", data.Q, data.Q.rows(), data.Q.rows());
    require_finite("response.states", r.states);
    const Eigen::VectorXd xqx = (r.states * data.Q).cwiseProduct(r.states).rowwise().sum();
    c.J_x = trapezoid(r.time, xqx);
  }
  if (r.control.size() != 0) {
    if (r.control.rows() != N) throw DimensionError("response.control", "must have one row per instant");
    require_finite("response.control", r.control);
    double e = 0.0;
    for (Eigen::Index k = 0; k + 1 < N; ++k) e += (r.time(k + 1) - r.time(k)) * r.control.row(k).squaredNorm();
    c.effort = std::sqrt(e);
  }
  if (r.actuator_force.size() != 0) {
    if (r.actuator_force.rows() != N) throw DimensionError("response.actuator_force", "must have one row per instant");
    require_finite("response.actuator_force", r.actuator_force);
    c.peak_actuator_force = r.actuator_force.cwiseAbs().maxCoeff();
  }
  c.actuator_capacity = data.actuator_capacity;
  return c;
}

/// The response of a building run from the engine's record: states
/// x = [q; q'; f_a / force_unit] (3 nf; force_unit as the model's, MN by default), outputs = absolute floor accelerations (nf),
/// disturbance = x_g'', inputs = u, state_cost = J_x (plants/building20.hpp
/// layout). kind = Relative subtracts x_g'' from the accelerations.
/// @throws DimensionError (a record of another layout), InvalidArgument (empty).
template <typename Scalar>
Building20Response building20_response(const simulate::Recorder<Scalar>& rec,
                                       AccelerationKind kind = AccelerationKind::Absolute,
                                       double force_unit = 1.0e6) {
  if (!(std::isfinite(force_unit) && force_unit > 0)) throw InvalidArgument("force_unit", "must be finite and > 0");
  if (rec.size() < 1) throw InvalidArgument("record", "is empty");
  const Eigen::Index nf = rec.output_size();
  if (nf < 1 || rec.state_size() != 3 * nf || rec.disturbance_size() != 1)
    throw DimensionError("record", "must have 3 nf states, nf outputs and one disturbance (the building layout)");
  Building20Response r;
  r.time = rec.time().template cast<double>();
  r.states = rec.states().template cast<double>();
  r.displacement = r.states.leftCols(nf);
  r.actuator_force = force_unit * r.states.rightCols(nf);
  r.acceleration = rec.outputs().template cast<double>();
  if (kind == AccelerationKind::Relative)
    r.acceleration.colwise() -= rec.disturbances().col(0).template cast<double>();
  r.control = rec.inputs().template cast<double>();
  r.energy = rec.state_cost().template cast<double>();
  return r;
}

/// Ratios to a reference run (Tables 5.8-5.11: reference = adaptive).
struct NormalisedCriteria {
  Eigen::Matrix<double, 9, 1> ratio;  ///< J1..J8, J_x over the reference's
  double average = 0.0;               ///< mean of the nine ("Avg.")
  double effort_squared_ratio = 0.0;  ///< ||u||^2 / ||u_ref||^2 (Figs. 5.33-5.36 (b))
};

/// @throws InvalidArgument (a zero or non-finite reference value).
inline NormalisedCriteria normalised(const Building20Criteria& c, const Building20Criteria& reference) {
  NormalisedCriteria n;
  const auto v = c.values(), r = reference.values();
  for (int i = 0; i < 9; ++i) {
    if (!(std::isfinite(r(i)) && r(i) != 0.0))
      throw InvalidArgument("reference", "criterion " + std::to_string(i + 1) + " is zero or not finite");
    n.ratio(i) = v(i) / r(i);
  }
  n.average = n.ratio.mean();
  n.effort_squared_ratio = reference.effort > 0 ? (c.effort * c.effort) / (reference.effort * reference.effort) : 0.0;
  return n;
}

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
inline const std::array<ThesisCriteriaTable, 4>& thesis_criteria_tables() {
  static const std::array<ThesisCriteriaTable, 4> t = {{
      {"kobe", "5.8", 40.0, 5.2356e6, 2.6240e8,
       {{{1, 1.0148, 1.0256}, {1, 1.3599, 1.9983}, {1, 1.0772, 1.2165}, {1, 1.1071, 1.1793},
         {1, 1.0398, 1.0331}, {1, 1.0566, 1.2102}, {1, 1.1106, 1.2455}, {1, 1.0812, 1.1197},
         {1, 1.1137, 1.4121}, {1, 1.1762, 1.2669}}}},
      {"el_centro", "5.9", 50.0, 3.7929e6, 1.8154e8,
       {{{1, 1.0109, 1.005}, {1, 1.1224, 1.6362}, {1, 1.141, 1.3143}, {1, 1.1266, 1.1365},
         {1, 1.0017, 1.0104}, {1, 1.0551, 1.0518}, {1, 1.1024, 1.2307}, {1, 1.0925, 1.1251},
         {1, 1.0838, 1.2199}, {1, 1.0921, 1.1922}}}},
      {"sine", "5.10", 15.0, 4.8862e5, 2.3932e7,
       {{{1, 1.3975, 1.8881}, {1, 0.99319, 1.1995}, {1, 1.4087, 1.5358}, {1, 1.2054, 0.85829},
         {1, 1.4361, 1.7241}, {1, 1.4026, 1.5008}, {1, 1.318, 1.4212}, {1, 1.1568, 1.2114},
         {1, 1.3579, 1.9204}, {1, 1.2974, 1.4733}}}},
      {"polyharmonic", "5.11", 40.0, 6.0809e6, 3.3035e8,
       {{{1, 1.0223, 1.0862}, {1, 1.022, 1.2661}, {1, 1.2507, 1.2964}, {1, 1.4402, 1.3507},
         {1, 1.1285, 1.1235}, {1, 1.1338, 1.1444}, {1, 1.1015, 1.2364}, {1, 1.0869, 1.1223},
         {1, 1.2823, 1.3912}, {1, 1.1631, 1.2241}}}},
  }};
  return t;
}

/// Row labels of the thesis tables.
inline const std::array<const char*, 10>& thesis_criteria_rows() {
  static const std::array<const char*, 10> r = {"J1", "J2", "J3", "J4", "J5", "J6", "J7", "J8", "J_x", "Avg"};
  return r;
}

/// The table of a scenario name. @throws InvalidArgument (unknown name).
inline const ThesisCriteriaTable& thesis_criteria_table(const std::string& scenario) {
  for (const ThesisCriteriaTable& t : thesis_criteria_tables())
    if (scenario == t.scenario) return t;
  throw InvalidArgument("scenario", "'" + scenario + "' is not one of kobe, el_centro, sine, polyharmonic");
}

}  // namespace plants
}  // namespace adastab
