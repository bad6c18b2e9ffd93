// examples/common/building20_study_controllers.cpp -- the building study's
// controller designs on the SM (building20_study.hpp, "Controllers").
#include "building20_study.hpp"

// Every design goes through the registry's factories (registry/factories.hpp),
// so the study and a user's own scenario build the same controllers from one
// problem description; only the output-feedback wrapper of the state-feedback
// AR-LQR is the study's own.
#include "adastab/control/ar_lqr_finite.hpp"
#include "adastab/control/ar_lqr_infinite.hpp"
#include "adastab/control/estimated_state_feedback.hpp"
#include "adastab/baseline/hinf.hpp"
#include "adastab/estimate/kalman.hpp"
#include "adastab/registry/factories.hpp"
#include "adastab/simulate/function_controller.hpp"

namespace adastab_examples {
namespace building {

namespace {

// Output feedback for the state-feedback AR-LQR: the steady-state Kalman
// estimate of the SM state (Eq. (5.46), one-sample delay).
std::unique_ptr<Controller> estimated(std::unique_ptr<Controller> inner,
                                      const adastab::estimate::KalmanModel<double>& model) {
  adastab::control::EstimatedStateFeedbackOptions<double> o;
  o.kalman.delay = adastab::estimate::MeasurementDelay::OneSample;
  return std::make_unique<adastab::control::EstimatedStateFeedback<double>>(std::move(inner), model, o);
}

}  // namespace

std::unique_ptr<Controller> make_controller(const std::string& name, const Building& b, const Settings& s,
                                            double rho) {
  const Sm& sm = b.sm;
  const Eigen::Index m = sm.floors();
  if (name == "uncontrolled")
    return std::make_unique<adastab::simulate::FunctionController<double>>(
        0, m, [](const adastab::ControllerInput<double>&, Eigen::Ref<Vec> u) { u.setZero(); }, 0, 0, 0,
        "Uncontrolled");
  // The SM, its energy cost and sampling; the sensors and noise are those of
  // the adaptive controllers' Kalman filter (Eq. (5.48)), one-sample delay.
  adastab::ControlProblem<double> p;
  p.A = sm.A();
  p.B = sm.B();
  p.Bz = sm.Bz();
  p.Q = sm.energy_weight();
  p.h = s.h;
  p.C = b.kalman.C;
  p.G = b.kalman.G;
  p.W = b.kalman.W;
  p.V = b.kalman.V;
  p.measurement_delay = true;
  if (name == "ar_lqr_infinite") {
    adastab::control::ArLqrInfiniteOptions<double> o;
    o.identifier = {s.identifier()};
    o.beta = s.beta;
    o.alpha_policy = s.alpha_policy == "exact" ? adastab::control::AlphaPolicy::Exact
                                               : adastab::control::AlphaPolicy::Cached;
    p.R = sm.control_weight(s.r);
    p.options["ar_lqr_infinite"] = o;
    if (s.state == "exact") return adastab::registry::make_ar_lqr_infinite(p);  // reads the SM state itself
    return estimated(adastab::registry::make_ar_lqr_infinite(p), b.kalman);
  }
  if (name == "ar_lqr_finite") {
    adastab::control::ArLqrFiniteOptions<double> o;
    o.identifier = {s.identifier()};
    // 0: no limit, the literal Algorithm 3.3 (the library's default is 1e3).
    o.max_disturbance_growth = s.max_growth > 0 ? s.max_growth : std::numeric_limits<double>::infinity();
    p.R = sm.control_weight(s.r);
    p.horizon = s.horizon;
    p.options["ar_lqr_finite"] = o;
    if (s.state == "exact") return adastab::registry::make_ar_lqr_finite(p);
    return estimated(adastab::registry::make_ar_lqr_finite(p), b.kalman);
  }
  if (!(rho > 0)) throw UsageError("controller '" + name + "' needs an R multiplier > 0");
  p.R = rho * Mat::Identity(m, m);
  if (name == "lqg") {
    // The LQR of the exactly sampled cost (zoh_cost: Qd ~ Q h, Rd ~ R h, so
    // R/Q has the meaning of the thesis' per-sample (5.51)).
    return adastab::registry::make_lqg(p);
  }
  if (name == "hinf") {
    // (5.52)-(5.53): w = x_g'', e = [Q^1/2 x; R^1/2 u], measurements [y; x_g'']
    // with the eps = 1e-3 sensor-noise regularisation (docs/baselines_hinf.md);
    // the sensor-noise covariance is not an H-infinity datum of the thesis.
    p.V.resize(0, 0);
    adastab::baseline::HinfOptions<double> o;
    o.gamma_relative_tolerance = s.hinf_gamma_tolerance;
    p.options["hinf"] = o;
    return adastab::registry::make_hinf(p);
  }
  throw UsageError("unknown controller '" + name + "' (known: " + join(controller_names()) + ")");
}

}  // namespace building
}  // namespace adastab_examples
