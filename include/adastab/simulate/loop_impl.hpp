#pragma once
// The bodies of the sampled-data loop (loop.hpp): setup, the step sequence
// 1-6 of the header comment, events, sensors and the failure statuses.
#include <sstream>

#include "adastab/simulate/loop.hpp"

namespace adastab {
namespace simulate {

template <typename Scalar>
SampledDataLoop<Scalar>::SampledDataLoop(Plant<Scalar>& plant, AdaptiveController<Scalar>& controller,
                                         LoopOptions<Scalar> options)
    : plant_(plant), controller_(controller), opt_(std::move(options)) {
  validate_options();
}

template <typename Scalar>
auto SampledDataLoop<Scalar>::set_disturbance(DisturbanceSignal f) -> SampledDataLoop& {
  disturbance_ = std::move(f);
  return *this;
}

template <typename Scalar>
auto SampledDataLoop<Scalar>::set_disturbance_sensor(DisturbanceSensor f) -> SampledDataLoop& {
  dist_sensor_ = std::move(f);
  return *this;
}

template <typename Scalar>
auto SampledDataLoop<Scalar>::set_parameter_sensor(ParameterSensor f) -> SampledDataLoop& {
  param_sensor_ = std::move(f);
  return *this;
}

template <typename Scalar>
auto SampledDataLoop<Scalar>::set_state_sensor(StateSensor f) -> SampledDataLoop& {
  state_sensor_ = std::move(f);
  return *this;
}

template <typename Scalar>
auto SampledDataLoop<Scalar>::set_observer(Observer f) -> SampledDataLoop& {
  observer_ = std::move(f);
  return *this;
}

template <typename Scalar>
auto SampledDataLoop<Scalar>::add_event(Event<Scalar> e) -> SampledDataLoop& {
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

template <typename Scalar>
auto SampledDataLoop<Scalar>::add_parameter_change(Scalar time, std::function<void(Plant<Scalar>&)> change,
                                                   std::string label) -> SampledDataLoop& {
  if (!change) throw InvalidArgument("change", "must be callable");
  Event<Scalar> e;
  e.time = time, e.change = std::move(change), e.label = std::move(label);
  return add_event(std::move(e));
}

template <typename Scalar>
auto SampledDataLoop<Scalar>::add_state_reset(Scalar time, const Vector& x, std::string label) -> SampledDataLoop& {
  Event<Scalar> e;
  e.time = time, e.reset_state = x, e.label = std::move(label);
  if (x.size() == 0) throw DimensionError("x", "reset state must not be empty");
  return add_event(std::move(e));
}

template <typename Scalar>
SimulationResult<Scalar> SampledDataLoop<Scalar>::run() {
  setup();
  SimulationResult<Scalar> res;
  res.record.configure(n_, m_, nz_, ny_, nd_, steps_ + 1);
  res.diagnostics.configure(controller_.diagnostics().channel_orders.size(), steps_ + 1);
  res.faults.active.reserve(static_cast<std::size_t>(steps_ + 1));
  res.faults.deadline_missed.reserve(static_cast<std::size_t>(steps_ + 1));
  res.faults.jitter.reserve(static_cast<std::size_t>(steps_ + 1));
  const bool faults = !opt_.faults.empty();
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
    std::uint64_t fault_mask = faults ? apply_sensor_faults(tk, pk) : 0;
    const Packet& given = (opt_.sensor_delay && k > 0) ? packets_[1 - cur] : pk;
    // 4. record and divergence check
    res.record.append(tk, x, u_prev_, z_k_, y_, given.d, Jx, Eu, false);
    res.diagnostics.append(controller_.diagnostics());
    res.faults.active.push_back(fault_mask);
    res.faults.deadline_missed.push_back(0);
    res.faults.jitter.push_back(Scalar(0));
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
    Scalar jitter = Scalar(0);
    if (faults) {
      // A missed deadline: the plant keeps the last command it received (its
      // actuator faults applied again below, so a fault starting now acts).
      bool missed = false;
      if (hold_left_ > 0) {
        --hold_left_;
        missed = true;
      } else if (opt_.faults.timing.missed_deadline_probability > 0 &&
                 fault_uniform_(fault_rng_) < opt_.faults.timing.missed_deadline_probability) {
        hold_left_ = opt_.faults.timing.hold_samples - 1;
        missed = true;
      }
      if (missed) u_ = u_cmd_last_;
      else u_cmd_last_ = u_;
      fault_mask |= apply_actuator_faults(tk, u_);
      res.faults.active.back() = fault_mask;
      res.faults.deadline_missed.back() = missed ? 1 : 0;
      if (!missed && opt_.faults.timing.jitter_fraction > 0)
        jitter = static_cast<Scalar>(fault_uniform_(fault_rng_) * opt_.faults.timing.jitter_fraction) * opt_.sample_time;
    }
    res.record.set_last_control(u_);
    res.record.set_last_fallback(controller_.diagnostics().fallback_active);
    res.diagnostics.set_last(controller_.diagnostics());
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
    // Jitter: the previous control acts on [t_k, t_k + delta), unless an
    // event falls inside that span (the event keeps its exact time).
    if (jitter > Scalar(0) && jitter < hk &&
        !(next_event < sorted_.size() && sorted_[next_event].time < tk + jitter)) {
      z_e_ = z_k_ + (jitter / hk) * (z_end_ - z_k_);
      u_tmp_ = u_;
      u_ = u_prev_;
      const bool ok_j = advance(s, jitter, z_s_, z_e_, cost_sum, Jx, Eu, res);
      u_ = u_tmp_;
      if (!ok_j) break;
      s = tk + jitter;
      z_s_ = z_e_;
      res.faults.jitter.back() = jitter;
    }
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

template <typename Scalar>
std::string SampledDataLoop<Scalar>::fmt(Scalar v) {
  std::ostringstream s;
  s.precision(6);
  s << static_cast<long double>(v);
  return s.str();
}

template <typename Scalar>
Scalar SampledDataLoop<Scalar>::time_at(Eigen::Index k) const {
  return k >= steps_ ? opt_.end_time : opt_.start_time + static_cast<Scalar>(k) * opt_.sample_time;
}

template <typename Scalar>
void SampledDataLoop<Scalar>::check_noise(const char* name, const Vector& s, Eigen::Index channels) {
  if (s.size() == 0) return;
  if (s.size() != 1 && s.size() != channels)
    throw DimensionError(name, "must be empty, of size 1 or of size " + std::to_string(channels) + " (is " +
                                   std::to_string(s.size()) + ")");
  if (!s.allFinite() || (s.array() < Scalar(0)).any())
    throw InvalidArgument(name, "must have finite entries >= 0");
}

template <typename Scalar>
void SampledDataLoop<Scalar>::validate_options() {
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
  validate_faults();
  const Scalar span = (opt_.end_time - opt_.start_time) / opt_.sample_time;
  if (!(span < Scalar(1e12))) throw InvalidArgument("options.sample_time", "gives too many steps");
  steps_ = static_cast<Eigen::Index>(std::ceil(static_cast<double>(span) - 1e-9));
  if (steps_ < 1) steps_ = 1;
  last_step_ = opt_.end_time - (opt_.start_time + static_cast<Scalar>(steps_ - 1) * opt_.sample_time);
  if (std::abs(static_cast<double>(last_step_ - opt_.sample_time)) <= 1e-9 * static_cast<double>(opt_.sample_time))
    last_step_ = opt_.sample_time;
}

template <typename Scalar>
void SampledDataLoop<Scalar>::setup() {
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
  stuck_ = Vector::Zero(static_cast<Eigen::Index>(opt_.faults.sensors.size()));
  stuck_set_.assign(opt_.faults.sensors.size(), 0);
  act_stuck_ = Vector::Zero(static_cast<Eigen::Index>(opt_.faults.actuators.size()));
  act_stuck_set_.assign(opt_.faults.actuators.size(), 0);
  fault_rng_.seed(opt_.faults.timing.seed);
  fault_normal_.reset();
  fault_uniform_.reset();
  hold_left_ = 0;
  u_cmd_last_ = u_init_;
  u_tmp_ = Vector::Zero(m_);
  check_fault_channels();
  // Stable insertion sort by time (few events). Not std::stable_sort: it
  // allocates a temporary buffer (nothrow operator new), and setup() is
  // meant to be cheap to repeat.
  sorted_ = events_;
  for (std::size_t i = 1; i < sorted_.size(); ++i)
    for (std::size_t j = i; j > 0 && sorted_[j].time < sorted_[j - 1].time; --j) std::swap(sorted_[j], sorted_[j - 1]);
}

template <typename Scalar>
void SampledDataLoop<Scalar>::add_noise(Eigen::Ref<Vector> v, const Vector& s) {
  if (s.size() == 0) return;
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (s(i) > Scalar(0)) v(i) += s(i) * static_cast<Scalar>(normal_(rng_));
}

template <typename Scalar>
bool SampledDataLoop<Scalar>::measure(Scalar t, const Vector& x, Packet& p, Scalar interval_cost,
                                     SimulationResult<Scalar>& res) {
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

template <typename Scalar>
bool SampledDataLoop<Scalar>::eval_disturbance(Scalar t, Vector& z, SimulationResult<Scalar>& res) {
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

template <typename Scalar>
bool SampledDataLoop<Scalar>::advance(Scalar t, Scalar h, const Vector& z0, const Vector& z1, Scalar& interval_cost,
                                     Scalar& Jx, Scalar& Eu, SimulationResult<Scalar>& res) {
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

template <typename Scalar>
bool SampledDataLoop<Scalar>::apply_event(const Event<Scalar>& e, Scalar t, Scalar Jx, Scalar Eu,
                                         SimulationResult<Scalar>& res) {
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

template <typename Scalar>
void SampledDataLoop<Scalar>::validate_faults() const {
  const auto& f = opt_.faults;
  if (f.sensors.size() + f.actuators.size() > 64)
    throw InvalidArgument("options.faults", "at most 64 sensor and actuator faults (the record's mask has 64 bits)");
  auto window = [](const std::string& name, Scalar start, Scalar end, Scalar value, bool nan_ok = false) {
    if (!std::isfinite(static_cast<double>(start))) throw InvalidArgument(name + ".start", "must be finite");
    if (!(end > start)) throw InvalidArgument(name + ".end", "must be > start (+inf: to the end of the run)");
    if (!std::isfinite(static_cast<double>(value)) && !(nan_ok && std::isnan(static_cast<double>(value))))
      throw InvalidArgument(name + ".value", nan_ok ? "must be finite or NaN (hold the last command)" : "must be finite");
  };
  for (std::size_t i = 0; i < f.sensors.size(); ++i) {
    const auto& s = f.sensors[i];
    const std::string name = "options.faults.sensors[" + std::to_string(i) + "]";
    window(name, s.start, s.end, s.value);
    if (s.channel < 0) throw InvalidArgument(name + ".channel", "must be >= 0");
    if (s.kind == SensorFaultKind::NoiseBurst && s.value < Scalar(0))
      throw InvalidArgument(name + ".value", "a noise burst's standard deviation must be >= 0");
  }
  for (std::size_t j = 0; j < f.actuators.size(); ++j) {
    const auto& a = f.actuators[j];
    const std::string name = "options.faults.actuators[" + std::to_string(j) + "]";
    window(name, a.start, a.end, a.value, a.kind == ActuatorFaultKind::Stuck);
    if (!(a.channel >= 0 && a.channel < plant_.input_size()))
      throw DimensionError(name + ".channel", "must be in [0, " + std::to_string(plant_.input_size()) +
                                                  "), the plant's inputs");
    if (a.kind == ActuatorFaultKind::GainLoss && !(a.value >= Scalar(0) && a.value <= Scalar(1)))
      throw InvalidArgument(name + ".value", "the remaining gain must be in [0, 1]");
    if (a.kind == ActuatorFaultKind::ReducedLimit && !(a.value >= Scalar(0)))
      throw InvalidArgument(name + ".value", "the reduced limit must be >= 0");
  }
  const auto& t = f.timing;
  if (!(t.missed_deadline_probability >= 0 && t.missed_deadline_probability <= 1))
    throw InvalidArgument("options.faults.timing.missed_deadline_probability", "must be in [0, 1]");
  if (t.hold_samples < 1) throw InvalidArgument("options.faults.timing.hold_samples", "must be >= 1");
  if (!(t.jitter_fraction >= 0 && t.jitter_fraction < 1))
    throw InvalidArgument("options.faults.timing.jitter_fraction", "must be in [0, 1)");
}

template <typename Scalar>
void SampledDataLoop<Scalar>::check_fault_channels() const {
  for (std::size_t i = 0; i < opt_.faults.sensors.size(); ++i) {
    const auto& s = opt_.faults.sensors[i];
    const Packet& p = packets_[0];
    const Eigen::Index size = s.signal == SensorSignal::State ? p.x.size()
                              : s.signal == SensorSignal::Measurement ? p.y.size()
                                                                      : p.d.size();
    if (size > 0 && s.channel >= size)  // a controller that reads none of the signal: the fault cannot act
      throw DimensionError("options.faults.sensors[" + std::to_string(i) + "].channel",
                           "must be < " + std::to_string(size) + ", the channels the controller '" +
                               controller_.name() + "' reads of that signal");
  }
}

template <typename Scalar>
std::uint64_t SampledDataLoop<Scalar>::apply_sensor_faults(Scalar t, Packet& p) {
  std::uint64_t mask = 0;
  for (std::size_t i = 0; i < opt_.faults.sensors.size(); ++i) {
    const auto& f = opt_.faults.sensors[i];
    Vector& v = f.signal == SensorSignal::State ? p.x : f.signal == SensorSignal::Measurement ? p.y : p.d;
    if (v.size() == 0) continue;
    Scalar& c = v(f.channel);
    if (!f.active(t)) {
      if (t < f.start) stuck_(static_cast<Eigen::Index>(i)) = c, stuck_set_[i] = 1;  // the last clean reading
      continue;
    }
    mask |= std::uint64_t(1) << i;
    switch (f.kind) {
      case SensorFaultKind::Dropout: c = std::numeric_limits<Scalar>::quiet_NaN(); break;
      case SensorFaultKind::Stuck:
        if (!stuck_set_[i]) stuck_(static_cast<Eigen::Index>(i)) = c, stuck_set_[i] = 1;
        c = stuck_(static_cast<Eigen::Index>(i));
        break;
      case SensorFaultKind::Bias: c += f.value; break;
      case SensorFaultKind::Drift: c += f.value * (t - f.start); break;
      case SensorFaultKind::NoiseBurst: c += f.value * static_cast<Scalar>(fault_normal_(fault_rng_)); break;
    }
  }
  return mask;
}

template <typename Scalar>
std::uint64_t SampledDataLoop<Scalar>::apply_actuator_faults(Scalar t, Vector& u) {
  std::uint64_t mask = 0;
  const std::size_t ns = opt_.faults.sensors.size();
  for (std::size_t j = 0; j < opt_.faults.actuators.size(); ++j) {
    const auto& f = opt_.faults.actuators[j];
    Scalar& c = u(f.channel);
    const auto jj = static_cast<Eigen::Index>(j);
    if (!f.active(t)) {
      if (t < f.start) act_stuck_(jj) = c, act_stuck_set_[j] = 1;  // the last command before the fault
      continue;
    }
    mask |= std::uint64_t(1) << (ns + j);
    switch (f.kind) {
      case ActuatorFaultKind::Loss: c = Scalar(0); break;
      case ActuatorFaultKind::Stuck:
        if (std::isnan(static_cast<double>(f.value))) {
          if (!act_stuck_set_[j]) act_stuck_(jj) = c, act_stuck_set_[j] = 1;
          c = act_stuck_(jj);
        } else {
          c = f.value;
        }
        break;
      case ActuatorFaultKind::GainLoss: c *= f.value; break;
      case ActuatorFaultKind::ReducedLimit: c = std::min(std::max(c, -f.value), f.value); break;
    }
  }
  return mask;
}

template <typename Scalar>
void SampledDataLoop<Scalar>::saturate(Vector& u) const {
  if (opt_.u_min.size() != 0) u = u.cwiseMax(opt_.u_min);
  if (opt_.u_max.size() != 0) u = u.cwiseMin(opt_.u_max);
}

template <typename Scalar>
SimulationResult<Scalar> simulate(Plant<Scalar>& plant, AdaptiveController<Scalar>& controller,
                                  const LoopOptions<Scalar>& options) {
  return SampledDataLoop<Scalar>(plant, controller, options).run();
}

}  // namespace simulate
}  // namespace adastab
