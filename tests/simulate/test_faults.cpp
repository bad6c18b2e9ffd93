// Fault injection in the sampled loop (simulate/faults.hpp): each sensor
// fault kind against the clean reading it replaces (what the controller
// receives, recorded by the controller itself), each actuator fault kind
// against the command (what the plant receives, in the record), missed
// deadlines (the held command, their frequency against the probability) and
// jitter against the closed form of an integrator, x' = u:
// x(t_{k+1}) = x(t_k) + delta u_{k-1} + (h - delta) u_k. And every error path.
#include "adastab/simulate/faults.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "adastab/simulate/function_controller.hpp"
#include "adastab/simulate/linear_plant.hpp"
#include "adastab/simulate/loop.hpp"
#include "support/loop_options.hpp"

namespace {
using adastab::ControllerInput;
using adastab::simulate::ActuatorFault;
using adastab::simulate::ActuatorFaultKind;
using adastab::simulate::FunctionController;
using adastab::simulate::LinearPlant;
using adastab::simulate::LoopOptions;
using adastab::simulate::SampledDataLoop;
using adastab::simulate::SensorFault;
using adastab::simulate::SensorFaultKind;
using adastab::simulate::SensorSignal;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;


// Records what it receives at every update, whichever law the base class
// picks (a NaN disturbance sample takes the state-feedback fallback).
class Recording final : public adastab::AdaptiveController<double> {
 public:
  Recording() : AdaptiveController(1, 1, 1, 0) {}
  const char* name() const noexcept override { return "Recording"; }
  std::vector<double> seen_x, seen_d, t;

 protected:
  void compute_control(const Input& in, Eigen::Ref<Vector> u) override { law(in, u); }
  void fallback_control(const Input& in, Eigen::Ref<Vector> u) override { law(in, u); }
  void state_feedback_fallback(const Input& in, Eigen::Ref<Vector> u) override { law(in, u); }

 private:
  void law(const Input& in, Eigen::Ref<Vector> u) {
    seen_x.push_back(in.state(0));
    seen_d.push_back(in.disturbance(0));
    t.push_back(in.time);
    u(0) = -0.5 * in.state(0);
  }
};

// x' = -x + u + z on one state, z(t) = t: the clean readings are known.
struct Rig {
  LinearPlant<double> plant{Mat::Constant(1, 1, -1.0), Mat::Constant(1, 1, 1.0), Mat::Constant(1, 1, 1.0)};
  Recording ctrl;
  std::vector<double>& seen_x = ctrl.seen_x;
  std::vector<double>& seen_d = ctrl.seen_d;
  std::vector<double>& t = ctrl.t;
  Rig() { plant.set_state(Vec::Ones(1)); }
};

TEST(Faults, SensorFaultsReplaceTheCleanReadingAsSpecified) {
  const double h = 0.1;
  auto o = adastab::test::loop_options(h, 3.0);
  // Channel 0 of the state: bias on [0.5, 1), drift from 2; of the disturbance: stuck from 1, dropout on [2.5, 2.8).
  SensorFault<double> bias{SensorSignal::State, 0, SensorFaultKind::Bias, 0.5, 1.0, 0.25};
  SensorFault<double> drift{SensorSignal::State, 0, SensorFaultKind::Drift, 2.0, 1e300, 3.0};
  SensorFault<double> stuck{SensorSignal::Disturbance, 0, SensorFaultKind::Stuck, 1.0, 2.5, 0.0};
  SensorFault<double> dead{SensorSignal::Disturbance, 0, SensorFaultKind::Dropout, 2.5, 2.8, 0.0};
  o.faults.sensors = {bias, drift, stuck, dead};
  Rig r;
  SampledDataLoop<double> loop(r.plant, r.ctrl, o);
  loop.set_disturbance([](double t, Eigen::Ref<Vec> z) { z(0) = t; });
  const auto res = loop.run();
  ASSERT_TRUE(res.completed()) << res.message;
  const auto X = res.record.states();
  ASSERT_EQ(r.t.size(), 30u);
  const double tol = 1e-12;
  double stuck_value = std::nan("");
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    const double t = r.t[k], x = X(Eigen::Index(k), 0);
    double ex = x;
    if (t >= 0.5 - tol && t < 1.0 - tol) ex = x + 0.25;
    if (t >= 2.0 - tol) ex = x + 3.0 * (t - 2.0);
    EXPECT_NEAR(r.seen_x[k], ex, 1e-12) << "t = " << t;
    EXPECT_NEAR(t, 0.1 * double(k), 1e-12);
    if (t < 1.0 - tol) {
      EXPECT_NEAR(r.seen_d[k], t, 1e-12) << "t = " << t;
      stuck_value = t;  // the last clean reading before the fault
    } else if (t < 2.5 - tol) {
      EXPECT_EQ(r.seen_d[k], stuck_value) << "t = " << t;
    } else if (t < 2.8 - tol) {
      EXPECT_TRUE(std::isnan(r.seen_d[k])) << "t = " << t;
    } else {
      EXPECT_NEAR(r.seen_d[k], t, 1e-12) << "t = " << t;
    }
    const bool b0 = (res.faults.active[k] >> 0) & 1u, b3 = (res.faults.active[k] >> 3) & 1u;
    EXPECT_EQ(b0, t >= 0.5 - tol && t < 1.0 - tol) << t;
    EXPECT_EQ(b3, t >= 2.5 - tol && t < 2.8 - tol) << t;
  }
  EXPECT_NEAR(stuck_value, 0.9, 1e-12);
  EXPECT_EQ(res.faults.rows_with(0), 5);  // t = 0.5 .. 0.9
  EXPECT_EQ(res.faults.rows_with(3), 3);  // t = 2.5, 2.6, 2.7
  // The controller's fallback for the dead disturbance sensor is on record.
  EXPECT_EQ(res.diagnostics.fallback_shares().by_reason[std::size_t(adastab::FallbackReason::NonFiniteDisturbance)], 3);
}

TEST(Faults, NoiseBurstHasTheStatedStandardDeviation) {
  auto o = adastab::test::loop_options(0.01, 40.0);
  o.faults.sensors = {SensorFault<double>{SensorSignal::State, 0, SensorFaultKind::NoiseBurst, 10.0, 30.0, 0.2}};
  Rig r;
  SampledDataLoop<double> loop(r.plant, r.ctrl, o);
  loop.set_disturbance([](double, Eigen::Ref<Vec> z) { z(0) = 0.0; });
  const auto res = loop.run();
  ASSERT_TRUE(res.completed()) << res.message;
  double s1 = 0, s2 = 0;
  int n = 0;
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    const double e = r.seen_x[k] - res.record.states()(Eigen::Index(k), 0);
    if (r.t[k] < 10.0 - 1e-9 || r.t[k] >= 30.0 - 1e-9) {
      EXPECT_EQ(e, 0.0) << r.t[k];
      continue;
    }
    s1 += e, s2 += e * e, ++n;
  }
  ASSERT_EQ(n, 2000);
  const double mean = s1 / n, sd = std::sqrt(s2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 5 * 0.2 / std::sqrt(n));
  EXPECT_NEAR(sd, 0.2, 5 * 0.2 / std::sqrt(2.0 * n));
}

// Two inputs, constant commands u = (2, -3): the plant receives the faulty values.
TEST(Faults, ActuatorFaultsActOnWhatThePlantReceives) {
  LinearPlant<double> plant(Mat::Identity(2, 2) * -1.0, Mat::Identity(2, 2));
  FunctionController<double> c(2, 2, [](const ControllerInput<double>&, Eigen::Ref<Vec> u) { u << 2.0, -3.0; }, 0, 0, 0,
                               "Constant");
  auto o = adastab::test::loop_options(0.1, 2.0);
  o.faults.actuators = {ActuatorFault<double>{0, ActuatorFaultKind::GainLoss, 0.2, 0.6, 0.25},
                        ActuatorFault<double>{0, ActuatorFaultKind::Stuck, 0.6, 1.0, 7.0},
                        ActuatorFault<double>{1, ActuatorFaultKind::ReducedLimit, 1.0, 1.5, 1.0},
                        ActuatorFault<double>{1, ActuatorFaultKind::Loss, 1.5, 1e300, 0.0}};
  SampledDataLoop<double> loop(plant, c, o);
  const auto res = loop.run();
  ASSERT_TRUE(res.completed()) << res.message;
  const auto t = res.record.time();
  const auto U = res.record.inputs();
  for (Eigen::Index k = 0; k + 1 < res.record.size(); ++k) {
    const double tk = t(k), eps = 1e-9;
    double u0 = 2.0, u1 = -3.0;
    if (tk >= 0.2 - eps && tk < 0.6 - eps) u0 = 0.5;
    if (tk >= 0.6 - eps && tk < 1.0 - eps) u0 = 7.0;
    if (tk >= 1.0 - eps && tk < 1.5 - eps) u1 = -1.0;
    if (tk >= 1.5 - eps) u1 = 0.0;
    EXPECT_DOUBLE_EQ(U(k, 0), u0) << tk;
    EXPECT_DOUBLE_EQ(U(k, 1), u1) << tk;
  }
  EXPECT_EQ(res.faults.rows_with(0), 4);
  EXPECT_EQ(res.faults.rows_with(3), 5);  // t = 1.5 .. 1.9 (the last row, t = 2, has no update)
}

// Stuck without a value (NaN) holds the command the plant received just before the onset.
TEST(Faults, AnActuatorStuckWithoutAValueHoldsTheLastCommand) {
  LinearPlant<double> plant(Mat::Constant(1, 1, -1.0), Mat::Constant(1, 1, 1.0));
  double k = 0;
  FunctionController<double> c(1, 1, [&k](const ControllerInput<double>&, Eigen::Ref<Vec> u) { u(0) = ++k; }, 0, 0, 0,
                               "Counter");
  auto o = adastab::test::loop_options(0.1, 2.0);
  o.faults.actuators = {ActuatorFault<double>{0, ActuatorFaultKind::Stuck, 0.5, 1.2, std::nan("")}};
  SampledDataLoop<double> loop(plant, c, o);
  const auto res = loop.run();
  ASSERT_TRUE(res.completed()) << res.message;
  const auto U = res.record.inputs();
  for (Eigen::Index i = 0; i + 1 < res.record.size(); ++i) {
    const bool stuck = i >= 5 && i < 12;  // t = 0.5 .. 1.1
    EXPECT_EQ(U(i, 0), stuck ? 5.0 : double(i + 1)) << i;  // 5: the command at t = 0.4
  }
}

// u_k = k + 1 (the update count): a missed deadline shows as a repeated value.
TEST(Faults, MissedDeadlinesHoldThePreviousCommandAtTheStatedRate) {
  LinearPlant<double> plant(Mat::Constant(1, 1, -1.0), Mat::Constant(1, 1, 1.0));
  double k = 0;
  FunctionController<double> c(1, 1, [&k](const ControllerInput<double>&, Eigen::Ref<Vec> u) { u(0) = ++k; }, 0, 0, 0,
                               "Counter");
  auto o = adastab::test::loop_options(0.01, 100.0);
  o.faults.timing.missed_deadline_probability = 0.1;
  o.faults.timing.hold_samples = 3;
  SampledDataLoop<double> loop(plant, c, o);
  const auto res = loop.run();
  ASSERT_TRUE(res.completed()) << res.message;
  const auto U = res.record.inputs();
  const Eigen::Index N = res.record.size() - 1;
  long long held = 0, onsets = 0;
  for (Eigen::Index i = 0; i < N; ++i) {
    const bool missed = res.faults.deadline_missed[std::size_t(i)] != 0;
    if (missed) {
      ++held;
      const double previous = i > 0 ? U(i - 1, 0) : 0.0;
      EXPECT_EQ(U(i, 0), previous) << i;  // the plant kept the previous command
      if (i == 0 || !res.faults.deadline_missed[std::size_t(i - 1)]) ++onsets;
    } else {
      EXPECT_EQ(U(i, 0), double(i + 1)) << i;  // the controller was updated every sample
    }
  }
  EXPECT_EQ(held, res.faults.missed_deadlines());
  // Onsets are Bernoulli(0.1) over the samples not already held: about N / (1 + 0.1 * 2) of them are drawn.
  const double drawn = double(N - held + onsets), p_hat = double(onsets) / drawn;
  EXPECT_NEAR(p_hat, 0.1, 5 * std::sqrt(0.1 * 0.9 / drawn));
  EXPECT_GE(held, 2 * onsets);  // runs of 3, cut only at the end
}

TEST(Faults, JitterDelaysTheNewControlAsTheIntegratorsClosedFormSays) {
  LinearPlant<double> plant(Mat::Zero(1, 1), Mat::Constant(1, 1, 1.0));  // x' = u
  double k = 0;
  FunctionController<double> c(1, 1, [&k](const ControllerInput<double>&, Eigen::Ref<Vec> u) { u(0) = ++k; }, 0, 0, 0,
                               "Counter");
  const double h = 0.1;
  auto o = adastab::test::loop_options(h, 5.0);
  o.faults.timing.jitter_fraction = 0.5;
  SampledDataLoop<double> loop(plant, c, o);
  const auto res = loop.run();
  ASSERT_TRUE(res.completed()) << res.message;
  const auto X = res.record.states();
  const auto U = res.record.inputs();
  double max_jitter = 0;
  for (Eigen::Index i = 0; i + 1 < res.record.size(); ++i) {
    const double d = res.faults.jitter[std::size_t(i)];
    EXPECT_GE(d, 0.0);
    EXPECT_LT(d, 0.5 * h);
    max_jitter = std::max(max_jitter, d);
    const double u_prev = i > 0 ? U(i - 1, 0) : 0.0;
    EXPECT_NEAR(X(i + 1, 0), X(i, 0) + d * u_prev + (h - d) * U(i, 0), 1e-11) << i;
  }
  EXPECT_GT(max_jitter, 0.4 * h);  // the draws cover the range
}

TEST(Faults, BadSchedulesNameTheEntryAndTheCondition) {
  LinearPlant<double> plant(Mat::Constant(1, 1, -1.0), Mat::Constant(1, 1, 1.0));
  auto c = FunctionController<double>::state_feedback(Mat::Constant(1, 1, 0.5));
  auto expect = [&](LoopOptions<double> o, const char* name) {
    try {
      SampledDataLoop<double> loop(plant, c, o);
      loop.run();
      ADD_FAILURE() << "no exception for " << name;
    } catch (const adastab::InvalidArgument& e) {  // DimensionError is one
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  auto o = adastab::test::loop_options(0.1, 1.0);
  auto a = o;
  a.faults.actuators = {ActuatorFault<double>{1, ActuatorFaultKind::Loss, 0.0, 1.0, 0.0}};
  expect(a, "options.faults.actuators[0].channel");
  a.faults.actuators = {ActuatorFault<double>{0, ActuatorFaultKind::GainLoss, 0.0, 1.0, 1.5}};
  expect(a, "options.faults.actuators[0].value");
  a.faults.actuators = {ActuatorFault<double>{0, ActuatorFaultKind::Loss, 0.5, 0.5, 0.0}};
  expect(a, "options.faults.actuators[0].end");
  auto s = o;
  s.faults.sensors = {SensorFault<double>{SensorSignal::State, 3, SensorFaultKind::Dropout, 0.0, 1.0, 0.0}};
  expect(s, "options.faults.sensors[0].channel");
  {
    // A signal the controller does not read at all: the fault never acts (no error).
    auto q = o;
    q.faults.sensors = {SensorFault<double>{SensorSignal::Measurement, 4, SensorFaultKind::Dropout, 0.0, 1.0, 0.0}};
    SampledDataLoop<double> loop(plant, c, q);
    const auto res = loop.run();
    ASSERT_TRUE(res.completed()) << res.message;
    EXPECT_EQ(res.faults.rows_with(0), 0);
  }
  s.faults.sensors = {SensorFault<double>{SensorSignal::State, 0, SensorFaultKind::NoiseBurst, 0.0, 1.0, -1.0}};
  expect(s, "options.faults.sensors[0].value");
  auto t = o;
  t.faults.timing.missed_deadline_probability = 1.5;
  expect(t, "options.faults.timing.missed_deadline_probability");
  t = o;
  t.faults.timing.hold_samples = 0;
  expect(t, "options.faults.timing.hold_samples");
  t = o;
  t.faults.timing.jitter_fraction = 1.0;
  expect(t, "options.faults.timing.jitter_fraction");
}

}  // namespace
