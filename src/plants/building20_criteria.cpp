// The building criteria (plants/building20_criteria.hpp): J1-J8 of Table 5.7,
// J_x (5.58), the effort, the thesis' Tables 5.6 and 5.8-5.11; the double
// instantiation of building20_response.
#include "adastab/plants/building20_criteria.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"

namespace adastab {
namespace plants {

template Building20Response building20_response<double>(const simulate::Recorder<double>&, AccelerationKind, double);

namespace {
double trapezoid(const Eigen::VectorXd& t, const Eigen::VectorXd& s2) {
  double I = 0.0;
  for (Eigen::Index k = 0; k + 1 < t.size(); ++k) I += 0.5 * (t(k + 1) - t(k)) * (s2(k) + s2(k + 1));
  return I;
}
}  // namespace

Eigen::Matrix<double, 9, 1> Building20Criteria::values() const {
  Eigen::Matrix<double, 9, 1> v;
  for (int i = 0; i < 8; ++i) v(i) = J[std::size_t(i)];
  v(8) = J_x;
  return v;
}

Building20Criteria building20_criteria(const Building20Response& r, const Building20CriteriaData& data) {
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

NormalisedCriteria normalised(const Building20Criteria& c, const Building20Criteria& reference) {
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

const std::array<ThesisCriteriaTable, 4>& thesis_criteria_tables() {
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

const std::array<const char*, 10>& thesis_criteria_rows() {
  static const std::array<const char*, 10> r = {"J1", "J2", "J3", "J4", "J5", "J6", "J7", "J8", "J_x", "Avg"};
  return r;
}

const ThesisCriteriaTable& thesis_criteria_table(const std::string& scenario) {
  for (const ThesisCriteriaTable& t : thesis_criteria_tables())
    if (scenario == t.scenario) return t;
  throw InvalidArgument("scenario", "'" + scenario + "' is not one of kobe, el_centro, sine, polyharmonic");
}

}  // namespace plants
}  // namespace adastab
