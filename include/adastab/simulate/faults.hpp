// adastab/simulate/faults.hpp -- faults the sampled-data loop injects: failed
// sensors, failed actuators and missed or late controller deadlines, as a
// value the loop takes (LoopOptions::faults), so that any study or user
// scenario can measure what a controller does when the hardware fails.
//
// Sensor faults act on what the controller receives at t_k (after the
// sensor maps and the measurement noise, before the one-sample delay), on one
// channel of one signal: the state measurement (in.state), the output
// measurement (in.measurement) or the disturbance measurement
// (in.disturbance). Active on [start, end):
//   Dropout     the channel reads NaN (a dead sensor)
//   Stuck       the channel repeats the value it read at the last sample
//               before `start` (the first sample's own value if none)
//   Bias        + value
//   Drift       + value * (t - start)
//   NoiseBurst  + value * N(0, 1) (its own generator, seeded by
//               TimingFaults::seed, so the ordinary measurement noise keeps
//               its sequence)
// Actuator faults act on what the plant receives on [t_k, t_{k+1}), after the
// loop's actuator limits, on one input channel; active when t_k is in
// [start, end):
//   Loss          u_j = 0 (no force)
//   Stuck         u_j = value; value NaN: the command the plant received at
//                 the last sample before `start` (the first command if none)
//   GainLoss      u_j = value * u_j, value in [0, 1] the remaining fraction
//   ReducedLimit  u_j clipped to [-value, value], value >= 0
// The record's control columns hold the control the plant received.
// Timing faults (TimingFaults), drawn per sample from a generator seeded by
// `seed`:
//   missed deadline  with probability missed_deadline_probability the
//                    update's result arrives too late: the controller is
//                    still updated (its identifier and filter see every
//                    sample), but the plant keeps the previous control for
//                    hold_samples samples (this one included);
//   jitter           the new control reaches the plant late by
//                    delta = U(0, jitter_fraction) h: the previous control acts on
//                    [t_k, t_k + delta). A sample with an event inside that
//                    span is not delayed (the event keeps its exact time).
// SimulationResult::faults records, per row, which schedule entries were
// active (bit i: sensor fault i; bit sensors.size() + j: actuator fault j),
// whether the deadline was missed and the jitter applied.
//
// A sensor fault on a signal the controller does not read at all (a state
// feedback has no output measurement) never acts, so that one schedule can
// serve a study's every controller; a channel beyond the signal's size of a
// controller that reads it is an error.
//
// Preconditions (checked by the loop's constructor and run(), names
// "options.faults.sensors[i].channel" etc.): channel inside the signal's size
// when the controller reads that signal (checked at run(), when the sizes are
// known); start < end; start finite;
// value finite (NaN allowed for an actuator's Stuck); GainLoss value in [0, 1]; ReducedLimit and NoiseBurst value
// >= 0; at most 64 sensor and actuator entries in all;
// missed_deadline_probability in [0, 1]; hold_samples >= 1; jitter_fraction
// in [0, 1). @throws adastab::InvalidArgument, adastab::DimensionError.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <limits>
#include <vector>

namespace adastab {
namespace simulate {

enum class SensorSignal { State, Measurement, Disturbance };
enum class SensorFaultKind { Dropout, Stuck, Bias, Drift, NoiseBurst };
enum class ActuatorFaultKind { Loss, Stuck, GainLoss, ReducedLimit };

template <typename Scalar>
struct SensorFault {
  SensorSignal signal = SensorSignal::Measurement;
  Eigen::Index channel = 0;
  SensorFaultKind kind = SensorFaultKind::Dropout;
  Scalar start = Scalar(0);
  Scalar end = std::numeric_limits<Scalar>::infinity();
  Scalar value = Scalar(0);  ///< bias, drift rate [1/s], noise std (by kind)
  bool active(Scalar t) const noexcept { return t >= start && t < end; }
};

template <typename Scalar>
struct ActuatorFault {
  Eigen::Index channel = 0;
  ActuatorFaultKind kind = ActuatorFaultKind::Loss;
  Scalar start = Scalar(0);
  Scalar end = std::numeric_limits<Scalar>::infinity();
  Scalar value = Scalar(0);  ///< stuck value (NaN: hold the last command), remaining gain, limit (by kind)
  bool active(Scalar t) const noexcept { return t >= start && t < end; }
};

struct TimingFaults {
  double missed_deadline_probability = 0;  ///< per sample, in [0, 1]
  int hold_samples = 1;                    ///< samples the previous control is kept, >= 1
  double jitter_fraction = 0;              ///< largest delay of the new control, fraction of h, [0, 1)
  std::uint64_t seed = 7;                  ///< generator of the timing faults and noise bursts
};

template <typename Scalar>
struct FaultSchedule {
  std::vector<SensorFault<Scalar>> sensors;
  std::vector<ActuatorFault<Scalar>> actuators;
  TimingFaults timing;
  bool empty() const noexcept {
    return sensors.empty() && actuators.empty() && timing.missed_deadline_probability == 0 &&
           timing.jitter_fraction == 0;
  }
};

/// Per row of a simulation: which faults acted (SimulationResult::faults).
template <typename Scalar>
struct FaultRecord {
  std::vector<std::uint64_t> active;        ///< bit i: sensors[i]; bit n_s + j: actuators[j]
  std::vector<unsigned char> deadline_missed;  ///< 1: the plant kept the previous control
  std::vector<Scalar> jitter;               ///< delay of the new control [s]
  std::size_t size() const noexcept { return active.size(); }
  /// Rows at which schedule entry `bit` was active.
  long long rows_with(int bit) const noexcept {
    long long c = 0;
    for (auto m : active) c += (m >> bit) & 1u;
    return c;
  }
  long long missed_deadlines() const noexcept {
    long long c = 0;
    for (auto d : deadline_missed) c += d;
    return c;
  }
};

}  // namespace simulate
}  // namespace adastab
