#pragma once
// adastab/plants/building20_criteria_impl.hpp -- the template body of building20_criteria.hpp (the record -> response map).

#include <Eigen/Dense>
#include <cmath>

#include "adastab/core/error.hpp"
#include "adastab/plants/building20_criteria.hpp"
#include "adastab/simulate/recorder.hpp"

namespace adastab {
namespace plants {

template <typename Scalar>
Building20Response building20_response(const simulate::Recorder<Scalar>& rec, AccelerationKind kind,
                                       double force_unit) {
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

}  // namespace plants
}  // namespace adastab
