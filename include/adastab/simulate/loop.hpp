// adastab/simulate/loop.hpp -- the sampled-data loop: a continuous plant
// (simulate/plant.hpp) under a controller (control/adaptive_controller.hpp)
// sampled every h, with zero-order hold on its output (thesis Eq. (3.21)).
//
// Time line (t_k = t_0 + k h, k = 0..N, t_N = t_end; a final partial step
// when t_end - t_0 is not a multiple of h)
// ---------------------------------------------------------------------
// At each sampling instant t_k:
//  1. events scheduled at t_k are applied (parameter change, then state
//     reset; both take effect for t >= t_k, Heaviside H(0) = 1 as Eq. (5.97));
//  2. the plant is sampled: x(t_k), z(t_k) (the disturbance signal), the
//     outputs y(t_k) = g(t_k, x, u(t_k^-), z) with the control held over the
//     previous interval (no algebraic loop through D; u(t_0^-) =
//     options.initial_control), and the running cost of the last interval
//         q_k = int_{t_{k-1}}^{t_k} x'Q x + (u + u_off)' R (u + u_off) dt
//     (exact, from the plant; NaN at k = 0) -- Eq. (4.31) for policy iteration;
//  3. the sensors make the controller's measurement: in.state = x or the
//     state sensor's map (error coordinates, a subset), in.measurement = y,
//     in.disturbance = z or the disturbance sensor's map (e.g. a friction
//     torque computed from the state), in.parameters = the parameter
//     sensor's map (e.g. the load's position and velocity, Sec. 5.3); seeded
//     Gaussian noise (standard deviations per channel) is added to state,
//     output and disturbance measurements; with sensor_delay the controller
//     receives the measurement (and running cost) of t_{k-1} instead (at k = 0
//     the first measurement);
//  4. the row of t_k is recorded (simulate/recorder.hpp) and the state is
//     checked: ||x||_inf > divergence_threshold stops the run (status
//     Diverged, the row is kept);
//  5. the controller is updated; its control is saturated to [u_min, u_max]
//     (the actuator; the controller's own saturation applies before) and held
//     on [t_k, t_{k+1}); its diagnostics after the update are recorded in
//     the row of t_k of SimulationResult::diagnostics; options.faults
//     (simulate/faults.hpp) act on the measurement of step 3 and on the
//     control here (actuator faults, missed deadlines, jitter), recorded in
//     SimulationResult::faults;
//  6. the plant advances to t_{k+1} with z first-order held between z(t_k)
//     and z(t_{k+1}) (or held at z(t_k): DisturbanceHold::ZeroOrder). An
//     event strictly inside the interval splits the step: the plant advances
//     to the event time, the event is applied there, and the plant advances
//     the rest of the interval with the same control (the controller is
//     sampled on its grid only).
// Failures never lose data: a non-finite state or cost (NonFiniteState), an
// integrator failure (IntegratorFailed, the CVODE flag in the message), an
// exception from the plant, controller or a callback stop the run with a
// status and a message; the record holds every row up to the last finite
// state. Only setup errors (inconsistent sizes, bad options) throw, before
// anything is simulated.
//
// Allocation: after setup (record sized for N + 1 rows, the plant's step
// exponential prepared) a step performs no heap allocation, provided the
// plant, the controller and the callbacks do not allocate (LinearPlant and
// every library controller do not). Events may allocate (new exponentials).
//
// Preconditions (checked by the constructor / run(); names as below)
// ---------------------------------------------------------------
//  options.sample_time finite > 0; start_time finite; end_time finite >
//  start_time; u_min/u_max empty or of size m, u_min <= u_max; noise standard
//  deviations empty, of size 1 (all channels) or of the channel count, finite
//  >= 0; divergence_threshold > 0 (may be +inf); Q, R, u_offset as
//  Plant::set_cost_weights (empty: I, I, 0); initial_control empty or size m,
//  finite; controller.input_size() = plant.input_size(); without a state
//  sensor controller.state_size() is 0 or n; measurement_size() is 0 or
//  plant.output_size(); without a disturbance sensor disturbance_size() is 0
//  or n_z; parameter_size() > 0 needs a parameter sensor; n_z > 0 needs a
//  disturbance signal; event times in [start_time, end_time], a reset state
//  of size n and finite.
// @throws adastab::DimensionError, adastab::InvalidArgument  setup errors only.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "adastab/control/adaptive_controller.hpp"
#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/simulate/plant.hpp"
#include "adastab/simulate/progress.hpp"
#include "adastab/simulate/diagnostics_record.hpp"
#include "adastab/simulate/faults.hpp"
#include "adastab/simulate/recorder.hpp"

namespace adastab {
namespace simulate {

/// How the disturbance signal enters the plant between two samples.
enum class DisturbanceHold {
  FirstOrder,  ///< linear between z(t_k) and z(t_{k+1}) (exact for sampled records)
  ZeroOrder,   ///< held at z(t_k)
};

/// How a run ended.
enum class SimulationStatus {
  Completed,         ///< reached end_time
  Diverged,          ///< ||x||_inf exceeded divergence_threshold
  NonFiniteState,    ///< the state or a cost integral became NaN/Inf
  IntegratorFailed,  ///< the plant threw NumericalError (e.g. a CVODE flag)
  PlantFailed,       ///< the plant threw another exception
  ControllerFailed,  ///< the controller threw
  CallbackFailed,    ///< a signal, sensor, event or observer callback threw
};

/// The status as a short phrase ("completed", "diverged", ...).
const char* to_string(SimulationStatus s) noexcept;

template <typename Scalar>
struct LoopOptions {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

  Scalar sample_time = Scalar(0);  ///< h [s], > 0
  Scalar start_time = Scalar(0);   ///< t_0 [s]
  Scalar end_time = Scalar(0);     ///< t_end [s], > t_0
  DisturbanceHold disturbance_hold = DisturbanceHold::FirstOrder;
  /// One-sample sensor delay: the controller at t_k receives the measurement of t_{k-1}.
  bool sensor_delay = false;
  /// Gaussian measurement noise standard deviations (empty: none; size 1: every
  /// channel; else one per channel of controller.state_size() / plant.output_size()
  /// / controller.disturbance_size()).
  Vector state_noise_std, output_noise_std, disturbance_noise_std;
  std::uint64_t noise_seed = 1;  ///< seed of the noise generator (std::mt19937_64)
  /// Actuator limits (empty: none).
  Vector u_min, u_max;
  /// Stop when ||x||_inf exceeds this (the run's status becomes Diverged).
  Scalar divergence_threshold = Scalar(1e12);
  /// Metric weights: J_x = int x'Q x, E_u = int (u + u_offset)' R (u + u_offset);
  /// empty: Q = I, R = I, u_offset = 0. The controller's running cost is J_x + E_u.
  Matrix Q, R;
  Vector u_offset;
  /// u(t_0^-), used for y(t_0) only (empty: 0).
  Vector initial_control;
  /// Progress on stderr (only when stderr is a terminal).
  bool show_progress = true;
  std::string progress_label = "simulation";
  /// Sensor, actuator and timing faults to inject (simulate/faults.hpp; empty: none).
  FaultSchedule<Scalar> faults;
};

/// Something that happens at `time`: a parameter change (`change` may swap
/// the plant's matrices or parameters) and/or a state reset.
template <typename Scalar>
struct Event {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  Scalar time = Scalar(0);
  std::function<void(Plant<Scalar>&)> change;  ///< empty: none
  Vector reset_state;                           ///< empty: no reset
  std::string label = "event";
};

/// An event as it happened, with the cumulative integrals at its time.
template <typename Scalar>
struct EventRecord {
  Scalar time = Scalar(0);
  std::string label;
  Scalar state_cost = Scalar(0);  ///< J_x(time)
  Scalar input_cost = Scalar(0);  ///< E_u(time)
};

template <typename Scalar>
struct SimulationResult {
  SimulationStatus status = SimulationStatus::Completed;
  std::string message;                     ///< empty when Completed
  Scalar stop_time = Scalar(0);            ///< time of the last recorded row
  Recorder<Scalar> record;                 ///< rows at the sampling instants
  /// The controller's diagnostics at the same rows (identified orders,
  /// rho(A_z), alpha, fallback reason) and the shares of its updates under
  /// each law (simulate/diagnostics_record.hpp).
  DiagnosticsRecord<Scalar> diagnostics;
  /// The faults that acted at each row (simulate/faults.hpp).
  FaultRecord<Scalar> faults;
  std::vector<EventRecord<Scalar>> events; ///< applied events, in order
  long long controller_updates = 0;
  double update_time_mean_us = 0;          ///< controller update() wall time
  double update_time_max_us = 0;
  bool completed() const noexcept { return status == SimulationStatus::Completed; }
};

template <typename Scalar>
class SampledDataLoop {
 public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using ConstRef = Eigen::Ref<const Vector>;
  /// z(t) (plant disturbance input, size n_z).
  using DisturbanceSignal = std::function<void(Scalar t, Eigen::Ref<Vector> z)>;
  /// d = sensor(t, x, z) (controller's in.disturbance, size disturbance_size()).
  using DisturbanceSensor = std::function<void(Scalar t, const ConstRef& x, const ConstRef& z, Eigen::Ref<Vector> d)>;
  /// gamma = sensor(t, x) (controller's in.parameters, size parameter_size()).
  using ParameterSensor = std::function<void(Scalar t, const ConstRef& x, Eigen::Ref<Vector> gamma)>;
  /// x_m = sensor(t, x) (controller's in.state, size state_size()).
  using StateSensor = std::function<void(Scalar t, const ConstRef& x, Eigen::Ref<Vector> xm)>;
  /// Called after each controller update with (k, t_k, x(t_k), applied u).
  using Observer = std::function<void(Eigen::Index k, Scalar t, const Vector& x, const Vector& u)>;

  /// @throws DimensionError, InvalidArgument (see the header comment).
  SampledDataLoop(Plant<Scalar>& plant, AdaptiveController<Scalar>& controller,
                  LoopOptions<Scalar> options);

  SampledDataLoop& set_disturbance(DisturbanceSignal f);
  SampledDataLoop& set_disturbance_sensor(DisturbanceSensor f);
  SampledDataLoop& set_parameter_sensor(ParameterSensor f);
  SampledDataLoop& set_state_sensor(StateSensor f);
  SampledDataLoop& set_observer(Observer f);

  /// @throws InvalidArgument (time outside [start, end], no action),
  ///         DimensionError (reset state size).
  SampledDataLoop& add_event(Event<Scalar> e);
  SampledDataLoop& add_parameter_change(Scalar time, std::function<void(Plant<Scalar>&)> change,
                                        std::string label = "parameter change");
  SampledDataLoop& add_state_reset(Scalar time, const Vector& x, std::string label = "state reset");

  const LoopOptions<Scalar>& options() const noexcept { return opt_; }
  /// Number of controller samples of a run (N: rows = N + 1).
  Eigen::Index steps() const noexcept { return steps_; }

  /// Simulates from plant.state() at start_time to end_time.
  /// @throws DimensionError, InvalidArgument for inconsistent setup (before
  /// anything is simulated); never during the run (see the status).
  SimulationResult<Scalar> run();

 private:
  struct Packet {
    Vector x, y, d, gamma;
    Scalar cost = std::numeric_limits<Scalar>::quiet_NaN();
  };

  static std::string fmt(Scalar v);
  Scalar time_at(Eigen::Index k) const;
  static void check_noise(const char* name, const Vector& s, Eigen::Index channels);
  void validate_options();
  void setup();
  void add_noise(Eigen::Ref<Vector> v, const Vector& s);
  bool measure(Scalar t, const Vector& x, Packet& p, Scalar interval_cost, SimulationResult<Scalar>& res);
  bool eval_disturbance(Scalar t, Vector& z, SimulationResult<Scalar>& res);
  bool advance(Scalar t, Scalar h, const Vector& z0, const Vector& z1, Scalar& interval_cost, Scalar& Jx,
               Scalar& Eu, SimulationResult<Scalar>& res);
  bool apply_event(const Event<Scalar>& e, Scalar t, Scalar Jx, Scalar Eu, SimulationResult<Scalar>& res);
  void saturate(Vector& u) const;
  void validate_faults() const;
  void check_fault_channels() const;
  std::uint64_t apply_sensor_faults(Scalar t, Packet& p);
  std::uint64_t apply_actuator_faults(Scalar t, Vector& u);

  Plant<Scalar>& plant_;
  AdaptiveController<Scalar>& controller_;
  LoopOptions<Scalar> opt_;
  DisturbanceSignal disturbance_;
  DisturbanceSensor dist_sensor_;
  ParameterSensor param_sensor_;
  StateSensor state_sensor_;
  Observer observer_;
  std::vector<Event<Scalar>> events_, sorted_;
  Eigen::Index steps_ = 0;
  Scalar last_step_ = Scalar(0);
  Eigen::Index n_ = 0, m_ = 0, nz_ = 0, ny_ = 0, nd_ = 0;
  Packet packets_[2];
  Vector z_k_, z_next_, z_end_, z_s_, z_e_, y_, u_, u_prev_, u_init_, sx_, sy_, sd_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  // Faults: the value each Stuck sensor fault holds, the timing generator,
  // the samples left of a missed deadline, the last command that reached the
  // plant before actuator faults, the new control during a jittered span.
  Vector stuck_, act_stuck_;
  std::vector<unsigned char> stuck_set_, act_stuck_set_;
  std::mt19937_64 fault_rng_;
  std::normal_distribution<double> fault_normal_{0.0, 1.0};
  std::uniform_real_distribution<double> fault_uniform_{0.0, 1.0};
  int hold_left_ = 0;
  Vector u_cmd_last_, u_tmp_;
};

/// One run: SampledDataLoop(plant, controller, options).run().
template <typename Scalar>
SimulationResult<Scalar> simulate(Plant<Scalar>& plant, AdaptiveController<Scalar>& controller,
                                  const LoopOptions<Scalar>& options);

}  // namespace simulate
}  // namespace adastab

#include "adastab/simulate/loop_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace simulate {
extern template class SampledDataLoop<double>;
extern template SimulationResult<double> simulate<double>(Plant<double>&, AdaptiveController<double>&,
                                                          const LoopOptions<double>&);
}  // namespace simulate
}  // namespace adastab
