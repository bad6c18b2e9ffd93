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
//     on [t_k, t_{k+1});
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
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "adastab/control/adaptive_controller.hpp"
#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/simulate/plant.hpp"
#include "adastab/simulate/progress.hpp"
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

inline const char* to_string(SimulationStatus s) noexcept {
  switch (s) {
    case SimulationStatus::Completed: return "completed";
    case SimulationStatus::Diverged: return "diverged";
    case SimulationStatus::NonFiniteState: return "non-finite state";
    case SimulationStatus::IntegratorFailed: return "integrator failed";
    case SimulationStatus::PlantFailed: return "plant failed";
    case SimulationStatus::ControllerFailed: return "controller failed";
    case SimulationStatus::CallbackFailed: return "callback failed";
  }
  return "unknown";
}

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
                  LoopOptions<Scalar> options)
      : plant_(plant), controller_(controller), opt_(std::move(options)) {
    validate_options();
  }

  SampledDataLoop& set_disturbance(DisturbanceSignal f) { disturbance_ = std::move(f); return *this; }
  SampledDataLoop& set_disturbance_sensor(DisturbanceSensor f) { dist_sensor_ = std::move(f); return *this; }
  SampledDataLoop& set_parameter_sensor(ParameterSensor f) { param_sensor_ = std::move(f); return *this; }
  SampledDataLoop& set_state_sensor(StateSensor f) { state_sensor_ = std::move(f); return *this; }
  SampledDataLoop& set_observer(Observer f) { observer_ = std::move(f); return *this; }

  /// @throws InvalidArgument (time outside [start, end], no action),
  ///         DimensionError (reset state size).
  SampledDataLoop& add_event(Event<Scalar> e) {
    if (!(std::isfinite(static_cast<double>(e.time)) && e.time >= opt_.start_time && e.time <= opt_.end_time))
      throw InvalidArgument("event.time", "must lie in [start_time, end_time]");
    if (!e.change && e.reset_state.size() == 0)
      throw InvalidArgument("event", "must change parameters or reset the state");
    if (e.reset_state.size() != 0) {
      require_size("event.reset_state", e.reset_state, plant_.state_size(), 1);
      require_finite("event.reset_state", e.reset_state);
    }
    events_.push_back(std::move(e));
    return *this;
  }
  SampledDataLoop& add_parameter_change(Scalar time, std::function<void(Plant<Scalar>&)> change,
                                        std::string label = "parameter change") {
    if (!change) throw InvalidArgument("change", "must be callable");
    Event<Scalar> e;
    e.time = time, e.change = std::move(change), e.label = std::move(label);
    return add_event(std::move(e));
  }
  SampledDataLoop& add_state_reset(Scalar time, const Vector& x, std::string label = "state reset") {
    Event<Scalar> e;
    e.time = time, e.reset_state = x, e.label = std::move(label);
    if (x.size() == 0) throw DimensionError("x", "reset state must not be empty");
    return add_event(std::move(e));
  }

  const LoopOptions<Scalar>& options() const noexcept { return opt_; }
  /// Number of controller samples of a run (N: rows = N + 1).
  Eigen::Index steps() const noexcept { return steps_; }

  /// Simulates from plant.state() at start_time to end_time.
  /// @throws DimensionError, InvalidArgument for inconsistent setup (before
  /// anything is simulated); never during the run (see the status).
  SimulationResult<Scalar> run() {
    setup();
    SimulationResult<Scalar> res;
    res.record.configure(n_, m_, nz_, ny_, nd_, steps_ + 1);
    res.events.reserve(events_.size());
    ProgressReporter progress(opt_.progress_label, steps_, opt_.show_progress);

    std::size_t next_event = 0;
    Scalar Jx = Scalar(0), Eu = Scalar(0);
    Scalar interval_cost = std::numeric_limits<Scalar>::quiet_NaN();
    double time_sum = 0, time_max = 0;
    int cur = 0;
    u_prev_ = u_init_;
    const Scalar tol = opt_.sample_time * Scalar(1e-9);

    auto stop = [&](SimulationStatus s, const std::string& msg) {
      res.status = s;
      res.message = msg;
    };

    bool ok = true;
    // z(t_0)
    if (!eval_disturbance(opt_.start_time, z_k_, res)) ok = false;

    for (Eigen::Index k = 0; ok && k <= steps_; ++k) {
      const Scalar tk = time_at(k);
      // 1. events at t_k
      while (next_event < sorted_.size() && sorted_[next_event].time <= tk + tol) {
        if (!apply_event(sorted_[next_event], tk, Jx, Eu, res)) { ok = false; break; }
        ++next_event;
      }
      if (!ok) break;
      const Vector& x = plant_.state();
      if (!x.allFinite()) {
        stop(SimulationStatus::NonFiniteState, "state not finite at t = " + fmt(tk));
        break;
      }
      // 2. sample the plant
      try {
        plant_.output(tk, u_prev_, z_k_, y_);
      } catch (const std::exception& e) {
        stop(SimulationStatus::PlantFailed, std::string("plant output at t = ") + fmt(tk) + ": " + e.what());
        break;
      }
      // 3. measurements
      Packet& pk = packets_[cur];
      if (!measure(tk, x, pk, interval_cost, res)) break;
      const Packet& given = (opt_.sensor_delay && k > 0) ? packets_[1 - cur] : pk;
      // 4. record and divergence check
      res.record.append(tk, x, u_prev_, z_k_, y_, given.d, Jx, Eu, false);
      res.stop_time = tk;
      const Scalar xmax = x.size() ? x.cwiseAbs().maxCoeff() : Scalar(0);
      if (xmax > opt_.divergence_threshold) {
        stop(SimulationStatus::Diverged, "||x||_inf = " + fmt(xmax) + " exceeded the divergence threshold " +
                                             fmt(opt_.divergence_threshold) + " at t = " + fmt(tk));
        break;
      }
      if (k == steps_) break;
      // 5. controller
      try {
        const ControllerInput<Scalar> in(tk, given.x, given.d, given.gamma, given.cost, given.y);
        u_ = controller_.update(in);
      } catch (const std::exception& e) {
        stop(SimulationStatus::ControllerFailed, std::string("controller '") + controller_.name() +
                                                     "' at t = " + fmt(tk) + ": " + e.what());
        break;
      }
      saturate(u_);
      res.record.set_last_control(u_);
      res.record.set_last_fallback(controller_.diagnostics().fallback_active);
      const double dt = controller_.diagnostics().last_update_seconds;
      time_sum += dt;
      time_max = std::max(time_max, dt);
      ++res.controller_updates;
      if (observer_) {
        try {
          observer_(k, tk, x, u_);
        } catch (const std::exception& e) {
          stop(SimulationStatus::CallbackFailed, std::string("observer at t = ") + fmt(tk) + ": " + e.what());
          break;
        }
      }
      progress.update(k, static_cast<double>(tk));
      // 6. advance to t_{k+1}
      const Scalar tk1 = time_at(k + 1);
      const Scalar hk = (k + 1 == steps_) ? last_step_ : opt_.sample_time;
      if (!eval_disturbance(tk1, z_next_, res)) break;
      if (opt_.disturbance_hold == DisturbanceHold::FirstOrder)
        z_end_ = z_next_;
      else
        z_end_ = z_k_;
      Scalar s = tk;
      z_s_ = z_k_;
      Scalar cost_sum = Scalar(0);
      bool step_ok = true;
      // events strictly inside (t_k, t_{k+1}) split the step
      while (next_event < sorted_.size() && sorted_[next_event].time < tk1 - tol) {
        const Event<Scalar>& e = sorted_[next_event];
        const Scalar te = e.time;
        z_e_ = z_k_ + ((te - tk) / hk) * (z_end_ - z_k_);
        if (!advance(s, te - s, z_s_, z_e_, cost_sum, Jx, Eu, res)) { step_ok = false; break; }
        if (!apply_event(e, te, Jx, Eu, res)) { step_ok = false; break; }
        ++next_event;
        s = te;
        z_s_ = z_e_;
      }
      if (!step_ok) break;
      const Scalar rest = (s == tk) ? hk : tk1 - s;
      if (!advance(s, rest, z_s_, z_end_, cost_sum, Jx, Eu, res)) break;
      interval_cost = cost_sum;
      z_k_ = z_next_;
      u_prev_ = u_;
      cur = 1 - cur;
    }
    progress.finish(res.record.size(), static_cast<double>(res.stop_time));
    if (res.controller_updates > 0) {
      res.update_time_mean_us = 1e6 * time_sum / static_cast<double>(res.controller_updates);
      res.update_time_max_us = 1e6 * time_max;
    }
    return res;
  }

 private:
  struct Packet {
    Vector x, y, d, gamma;
    Scalar cost = std::numeric_limits<Scalar>::quiet_NaN();
  };

  static std::string fmt(Scalar v) {
    std::ostringstream s;
    s.precision(6);
    s << static_cast<long double>(v);
    return s.str();
  }

  Scalar time_at(Eigen::Index k) const {
    return k >= steps_ ? opt_.end_time : opt_.start_time + static_cast<Scalar>(k) * opt_.sample_time;
  }

  static void check_noise(const char* name, const Vector& s, Eigen::Index channels) {
    if (s.size() == 0) return;
    if (s.size() != 1 && s.size() != channels)
      throw DimensionError(name, "must be empty, of size 1 or of size " + std::to_string(channels) + " (is " +
                                     std::to_string(s.size()) + ")");
    if (!s.allFinite() || (s.array() < Scalar(0)).any())
      throw InvalidArgument(name, "must have finite entries >= 0");
  }

  void validate_options() {
    const Eigen::Index m = plant_.input_size();
    require_positive("options.sample_time", opt_.sample_time);
    if (!std::isfinite(static_cast<double>(opt_.start_time)))
      throw InvalidArgument("options.start_time", "must be finite");
    if (!(std::isfinite(static_cast<double>(opt_.end_time)) && opt_.end_time > opt_.start_time))
      throw InvalidArgument("options.end_time", "must be finite and > start_time");
    if (opt_.u_min.size() != 0) require_size("options.u_min", opt_.u_min, m, 1);
    if (opt_.u_max.size() != 0) require_size("options.u_max", opt_.u_max, m, 1);
    if (opt_.u_min.hasNaN()) throw InvalidArgument("options.u_min", "must not contain NaN");
    if (opt_.u_max.hasNaN()) throw InvalidArgument("options.u_max", "must not contain NaN");
    if (opt_.u_min.size() != 0 && opt_.u_max.size() != 0 && (opt_.u_min.array() > opt_.u_max.array()).any())
      throw InvalidArgument("options.u_min", "must be <= options.u_max componentwise");
    if (!(opt_.divergence_threshold > Scalar(0)))
      throw InvalidArgument("options.divergence_threshold", "must be > 0 (may be +inf)");
    if (opt_.initial_control.size() != 0) {
      require_size("options.initial_control", opt_.initial_control, m, 1);
      require_finite("options.initial_control", opt_.initial_control);
    }
    // Throws on bad weights (sizes, symmetry, definiteness) now, not at run().
    const Eigen::Index n = plant_.state_size();
    if (opt_.Q.size() != 0) require_size("options.Q", opt_.Q, n, n);
    if (opt_.R.size() != 0) require_size("options.R", opt_.R, m, m);
    if (controller_.input_size() != m)
      throw DimensionError("controller", std::string("'") + controller_.name() + "' has " +
                                             std::to_string(controller_.input_size()) +
                                             " inputs, the plant " + std::to_string(m));
    check_noise("options.state_noise_std", opt_.state_noise_std, controller_.state_size());
    check_noise("options.output_noise_std", opt_.output_noise_std, plant_.output_size());
    check_noise("options.disturbance_noise_std", opt_.disturbance_noise_std, controller_.disturbance_size());
    const Scalar span = (opt_.end_time - opt_.start_time) / opt_.sample_time;
    if (!(span < Scalar(1e12))) throw InvalidArgument("options.sample_time", "gives too many steps");
    steps_ = static_cast<Eigen::Index>(std::ceil(static_cast<double>(span) - 1e-9));
    if (steps_ < 1) steps_ = 1;
    last_step_ = opt_.end_time - (opt_.start_time + static_cast<Scalar>(steps_ - 1) * opt_.sample_time);
    if (std::abs(static_cast<double>(last_step_ - opt_.sample_time)) <= 1e-9 * static_cast<double>(opt_.sample_time))
      last_step_ = opt_.sample_time;
  }

  void setup() {
    validate_options();
    n_ = plant_.state_size(), m_ = plant_.input_size(), nz_ = plant_.disturbance_size(), ny_ = plant_.output_size();
    const Eigen::Index ncx = controller_.state_size(), ncy = controller_.measurement_size();
    nd_ = controller_.disturbance_size();
    const Eigen::Index np = controller_.parameter_size();
    const std::string cname = std::string("'") + controller_.name() + "'";
    if (!state_sensor_ && ncx != 0 && ncx != n_)
      throw DimensionError("controller", cname + " reads " + std::to_string(ncx) + " states, the plant has " +
                                             std::to_string(n_) + "; set a state sensor");
    if (ncy != 0 && ncy != ny_)
      throw DimensionError("controller", cname + " reads " + std::to_string(ncy) + " outputs, the plant has " +
                                             std::to_string(ny_));
    if (!dist_sensor_ && nd_ != 0 && nd_ != nz_)
      throw DimensionError("controller", cname + " reads " + std::to_string(nd_) +
                                             " disturbance samples, the plant has " + std::to_string(nz_) +
                                             " disturbance inputs; set a disturbance sensor");
    if (np > 0 && !param_sensor_)
      throw InvalidArgument("parameter sensor", cname + " reads " + std::to_string(np) +
                                                    " parameters; set a parameter sensor");
    if (nz_ > 0 && !disturbance_)
      throw InvalidArgument("disturbance", "the plant has " + std::to_string(nz_) +
                                               " disturbance inputs; set a disturbance signal");
    plant_.set_cost_weights(opt_.Q.size() ? opt_.Q : Matrix::Identity(n_, n_),
                            opt_.R.size() ? opt_.R : Matrix::Identity(m_, m_), opt_.u_offset);
    plant_.prepare(opt_.sample_time);
    if (last_step_ != opt_.sample_time) plant_.prepare(last_step_);
    for (Packet& p : packets_) {
      p.x = Vector::Zero(ncx);
      p.y = Vector::Zero(ncy);
      p.d = Vector::Zero(nd_);
      p.gamma = Vector::Zero(np);
      p.cost = std::numeric_limits<Scalar>::quiet_NaN();
    }
    z_k_ = Vector::Zero(nz_), z_next_ = Vector::Zero(nz_), z_end_ = Vector::Zero(nz_);
    z_s_ = Vector::Zero(nz_), z_e_ = Vector::Zero(nz_);
    y_ = Vector::Zero(ny_);
    u_ = Vector::Zero(m_);
    u_init_ = opt_.initial_control.size() ? opt_.initial_control : Vector::Zero(m_);
    u_prev_ = u_init_;
    auto broadcast = [](const Vector& s, Eigen::Index k) -> Vector {
      if (s.size() == 1) return Vector::Constant(k, s(0));
      return s;
    };
    sx_ = broadcast(opt_.state_noise_std, ncx);
    sy_ = broadcast(opt_.output_noise_std, ncy > 0 ? ny_ : 0);
    sd_ = broadcast(opt_.disturbance_noise_std, nd_);
    if (ncy == 0) sy_.resize(0);
    rng_.seed(opt_.noise_seed);
    normal_.reset();
    // Stable insertion sort by time (few events). Not std::stable_sort: its
    // temporary buffer comes from the nothrow operator new, which the tests'
    // allocation counter does not replace (ASan reports a new/free mismatch).
    sorted_ = events_;
    for (std::size_t i = 1; i < sorted_.size(); ++i)
      for (std::size_t j = i; j > 0 && sorted_[j].time < sorted_[j - 1].time; --j) std::swap(sorted_[j], sorted_[j - 1]);
  }

  void add_noise(Eigen::Ref<Vector> v, const Vector& s) {
    if (s.size() == 0) return;
    for (Eigen::Index i = 0; i < v.size(); ++i)
      if (s(i) > Scalar(0)) v(i) += s(i) * static_cast<Scalar>(normal_(rng_));
  }

  bool measure(Scalar t, const Vector& x, Packet& p, Scalar interval_cost, SimulationResult<Scalar>& res) {
    try {
      if (p.x.size() > 0) {
        if (state_sensor_) state_sensor_(t, x, p.x); else p.x = x;
        add_noise(p.x, sx_);
      }
      if (p.y.size() > 0) {
        p.y = y_;
        add_noise(p.y, sy_);
      }
      if (p.d.size() > 0) {
        if (dist_sensor_) dist_sensor_(t, x, z_k_, p.d); else p.d = z_k_;
        add_noise(p.d, sd_);
      }
      if (p.gamma.size() > 0) param_sensor_(t, x, p.gamma);
    } catch (const std::exception& e) {
      res.status = SimulationStatus::CallbackFailed;
      res.message = std::string("sensor at t = ") + fmt(t) + ": " + e.what();
      return false;
    }
    p.cost = interval_cost;
    return true;
  }

  bool eval_disturbance(Scalar t, Vector& z, SimulationResult<Scalar>& res) {
    if (nz_ == 0) return true;
    try {
      disturbance_(t, z);
    } catch (const std::exception& e) {
      res.status = SimulationStatus::CallbackFailed;
      res.message = std::string("disturbance signal at t = ") + fmt(t) + ": " + e.what();
      return false;
    }
    if (!z.allFinite()) {
      res.status = SimulationStatus::CallbackFailed;
      res.message = "disturbance signal not finite at t = " + fmt(t);
      return false;
    }
    return true;
  }

  bool advance(Scalar t, Scalar h, const Vector& z0, const Vector& z1, Scalar& interval_cost, Scalar& Jx,
               Scalar& Eu, SimulationResult<Scalar>& res) {
    StepCost<Scalar> c;
    try {
      c = plant_.advance(t, h, u_, z0, z1);
    } catch (const NumericalError& e) {
      res.status = SimulationStatus::IntegratorFailed;
      res.message = std::string("plant '") + plant_.name() + "' over [" + fmt(t) + ", " + fmt(t + h) + "]: " + e.what();
      return false;
    } catch (const std::exception& e) {
      res.status = SimulationStatus::PlantFailed;
      res.message = std::string("plant '") + plant_.name() + "' over [" + fmt(t) + ", " + fmt(t + h) + "]: " + e.what();
      return false;
    }
    if (!plant_.state().allFinite() || !std::isfinite(static_cast<double>(c.state_cost)) ||
        !std::isfinite(static_cast<double>(c.input_cost))) {
      res.status = SimulationStatus::NonFiniteState;
      res.message = "state or cost became non-finite over [" + fmt(t) + ", " + fmt(t + h) + "]";
      return false;
    }
    Jx += c.state_cost;
    Eu += c.input_cost;
    interval_cost += c.state_cost + c.input_cost;
    return true;
  }

  bool apply_event(const Event<Scalar>& e, Scalar t, Scalar Jx, Scalar Eu, SimulationResult<Scalar>& res) {
    try {
      if (e.change) e.change(plant_);
      if (e.reset_state.size() != 0) plant_.set_state(e.reset_state);
      plant_.notify_discontinuity();
    } catch (const std::exception& ex) {
      res.status = SimulationStatus::CallbackFailed;
      res.message = "event '" + e.label + "' at t = " + fmt(t) + ": " + ex.what();
      return false;
    }
    EventRecord<Scalar> r;
    r.time = e.time;
    r.label = e.label;
    r.state_cost = Jx;
    r.input_cost = Eu;
    res.events.push_back(std::move(r));
    return true;
  }

  void saturate(Vector& u) const {
    if (opt_.u_min.size() != 0) u = u.cwiseMax(opt_.u_min);
    if (opt_.u_max.size() != 0) u = u.cwiseMin(opt_.u_max);
  }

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
};

/// One run: SampledDataLoop(plant, controller, options).run().
template <typename Scalar>
SimulationResult<Scalar> simulate(Plant<Scalar>& plant, AdaptiveController<Scalar>& controller,
                                  const LoopOptions<Scalar>& options) {
  return SampledDataLoop<Scalar>(plant, controller, options).run();
}

}  // namespace simulate
}  // namespace adastab
