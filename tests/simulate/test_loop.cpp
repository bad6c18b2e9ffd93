// SampledDataLoop (simulate/loop.hpp): the sampled loop with a fixed LQR gain
// against the discrete closed-loop recursion and zoh_cost's exactly
// discretised cost (independent code path), sensor delay, seeded noise,
// saturation, sensors passed to the controller, the first-order hold against
// a closed form, events (parameter change and state reset at and between
// sampling instants), divergence and failures with the partial record kept,
// the allocation-free stepping, and the setup preconditions.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
#include "support/allocation_counter.hpp"  // counts every allocation of the process

#include "adastab/simulate/loop.hpp"
#include "support/loop_options.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <optional>
#include <random>
#include <vector>

#include "adastab/discretize/zoh.hpp"
#include "adastab/linalg/riccati.hpp"
#include "adastab/simulate/function_controller.hpp"
#include "adastab/simulate/linear_plant.hpp"
#include "adastab/simulate/metrics.hpp"
#include "support/random_systems.hpp"

namespace {
using adastab::ControllerInput;
using adastab::simulate::DisturbanceHold;
using adastab::simulate::FunctionController;
using adastab::simulate::LinearPlant;
using adastab::simulate::LoopOptions;
using adastab::simulate::Plant;
using adastab::simulate::SampledDataLoop;
using adastab::simulate::SimulationStatus;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using CRef = Eigen::Ref<const Vec>;
using Ctrl = FunctionController<double>;
using Input = ControllerInput<double>;


Mat scalar(double v) { return Mat::Constant(1, 1, v); }

TEST(Loop, LqrGainReproducesTheDiscreteClosedLoopAndItsExactCost) {
  std::mt19937 rng(21);
  const auto sys = adastab::test::mechanical_system<double>(2, 1, rng);
  const Mat Q = adastab::test::random_spd<double>(4, rng), R = scalar(0.5);
  const double h = 0.05, T = 5.0;
  const auto d = adastab::discretize::zoh_cost(sys.A, sys.B, Q, R, h);
  adastab::linalg::RiccatiOptions<double> ro;
  ro.N = d.Nd;
  const Mat K = adastab::linalg::solve_dare(d.Ad, d.Bd, d.Qd, d.Rd, ro).K;
  // J_x alone: the exactly discretised cost with R = 0 (cross terms included).
  const auto dx = adastab::discretize::zoh_cost(sys.A, sys.B, Q, Mat::Zero(1, 1), h);

  LinearPlant<double> plant(sys.A, sys.B);
  const Vec x0 = adastab::test::random_gaussian<double>(4, 1, rng);
  plant.set_state(x0);
  Ctrl lqr = Ctrl::state_feedback(K);
  auto o = adastab::test::loop_options(h, T);
  o.Q = Q;
  o.R = R;
  const auto res = SampledDataLoop<double>(plant, lqr, o).run();
  ASSERT_TRUE(res.completed()) << res.message;
  ASSERT_EQ(res.record.size(), 101);

  Vec x = x0;
  double Jx = 0, J = 0, worst = 0, worst_u = 0;
  for (Eigen::Index k = 0; k < 100; ++k) {
    const Vec xr = res.record.states().row(k).transpose();
    worst = std::max(worst, (xr - x).norm() / x0.norm());
    const Vec u = -K * x;
    worst_u = std::max(worst_u, (res.record.inputs().row(k).transpose() - u).norm() / (1 + u.norm()));
    Jx += x.dot(dx.Qd * x) + 2 * x.dot(dx.Nd * u) + u.dot(dx.Rd * u);
    J += x.dot(d.Qd * x) + 2 * x.dot(d.Nd * u) + u.dot(d.Rd * u);
    x = d.Ad * x + d.Bd * u;
  }
  worst = std::max(worst, (res.record.states().row(100).transpose() - x).norm() / x0.norm());
  const auto tot = adastab::simulate::total_cost(res);
  std::printf("loop vs recursion: state %.2e, control %.2e; J_x %.15g vs %.15g; J %.15g vs %.15g\n", worst, worst_u,
              tot.J_x, Jx, tot.J, J);
  EXPECT_LT(worst, 1e-13);
  EXPECT_LT(worst_u, 1e-13);
  EXPECT_NEAR(tot.J_x, Jx, 1e-12 * Jx);
  EXPECT_NEAR(tot.J, J, 1e-12 * J);
  EXPECT_EQ(res.controller_updates, 100);
  EXPECT_GE(res.update_time_max_us, res.update_time_mean_us);
}

// A controller u = -k x_1 that stores what it received.
struct Recording {
  std::vector<Vec> states, disturbances, parameters, measurements;
  std::vector<double> costs, times;
};
Ctrl recording_controller(Recording& r, Eigen::Index n, Eigen::Index m, double k, Eigen::Index nd = 0,
                          Eigen::Index np = 0, Eigen::Index ny = 0) {
  return Ctrl(n, m,
              [&r, k, n](const Input& in, Eigen::Ref<Vec> u) {
                r.states.push_back(in.state);
                r.disturbances.push_back(in.disturbance);
                r.parameters.push_back(in.parameters);
                r.measurements.push_back(in.measurement);
                r.costs.push_back(in.running_cost);
                r.times.push_back(in.time);
                u.setConstant(n > 0 ? -k * in.state(0) : 0.0);
              },
              nd, np, ny);
}

TEST(Loop, SensorDelayShiftsTheMeasurementAndItsRunningCostByOneSample) {
  Mat A(2, 2);
  A << 0, 1, -4, -0.2;
  const Mat B = (Mat(2, 1) << 0, 1).finished();
  for (const bool delay : {false, true}) {
    LinearPlant<double> plant(A, B);
    plant.set_state((Vec(2) << 1, 0).finished());
    Recording got;
    Ctrl c = recording_controller(got, 2, 1, 3.0);
    auto o = adastab::test::loop_options(0.1, 3.0);
    o.sensor_delay = delay;
    const auto res = SampledDataLoop<double>(plant, c, o).run();
    ASSERT_TRUE(res.completed());
    const auto& rec = res.record;
    const Eigen::Index N = rec.size() - 1;
    ASSERT_EQ(static_cast<Eigen::Index>(got.states.size()), N);
    EXPECT_TRUE(std::isnan(got.costs[0]));
    for (Eigen::Index k = 0; k < N; ++k) {
      const Eigen::Index j = delay ? std::max<Eigen::Index>(k - 1, 0) : k;  // sample the controller saw
      EXPECT_EQ(got.states[k], rec.states().row(j).transpose()) << "k = " << k;
      EXPECT_DOUBLE_EQ(got.times[k], rec.time()(k));
      if (j >= 1) {
        const double q = (rec.state_cost()(j) + rec.input_cost()(j)) - (rec.state_cost()(j - 1) + rec.input_cost()(j - 1));
        EXPECT_NEAR(got.costs[k], q, 1e-14 * (1 + q)) << "k = " << k;
      } else {
        EXPECT_TRUE(std::isnan(got.costs[k])) << "k = " << k;
      }
    }
  }
}

TEST(Loop, SeededGaussianNoiseOnStateOutputAndDisturbance) {
  // x' = -x stays at 0, z = 0: every measured value is pure noise.
  LinearPlant<double> plant(scalar(-1), Mat::Zero(1, 1), scalar(1), Mat::Ones(2, 1), Mat::Zero(2, 1), Mat::Zero(2, 1));
  auto run = [&](std::uint64_t seed, Recording& got) {
    plant.set_state(Vec::Zero(1));
    Ctrl c = recording_controller(got, 1, 1, 0.0, 1, 0, 2);
    auto o = adastab::test::loop_options(0.01, 50.0);
    o.state_noise_std = Vec::Constant(1, 0.1);
    o.output_noise_std = (Vec(2) << 0.5, 2.0).finished();
    o.disturbance_noise_std = Vec::Constant(1, 3.0);
    o.noise_seed = seed;
    SampledDataLoop<double> loop(plant, c, o);
    loop.set_disturbance([](double, Eigen::Ref<Vec> z) { z.setZero(); });
    return loop.run();
  };
  Recording a, b, c;
  const auto ra = run(42, a);
  run(42, b);
  run(43, c);
  ASSERT_TRUE(ra.completed());
  auto stats = [](const std::vector<Vec>& v, Eigen::Index i) {
    double s = 0, s2 = 0;
    for (const Vec& e : v) s += e(i), s2 += e(i) * e(i);
    const double n = static_cast<double>(v.size()), mean = s / n;
    return std::make_pair(mean, std::sqrt(s2 / n - mean * mean));
  };
  const auto sx = stats(a.states, 0), sy0 = stats(a.measurements, 0), sy1 = stats(a.measurements, 1),
             sd = stats(a.disturbances, 0);
  std::printf("noise std: state %.4f (0.1), outputs %.4f (0.5) %.4f (2), disturbance %.4f (3)\n", sx.second,
              sy0.second, sy1.second, sd.second);
  EXPECT_NEAR(sx.second, 0.1, 0.003);  // 5000 samples: relative sampling error ~1 %
  EXPECT_NEAR(sy0.second, 0.5, 0.015);
  EXPECT_NEAR(sy1.second, 2.0, 0.06);
  EXPECT_NEAR(sd.second, 3.0, 0.09);
  EXPECT_NEAR(sx.first, 0.0, 0.005);
  EXPECT_EQ(a.states, b.states);  // same seed, same noise
  EXPECT_NE(a.states, c.states);
  // The recorded state and outputs are the noise-free plant values.
  EXPECT_EQ(ra.record.states().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(ra.record.outputs().cwiseAbs().maxCoeff(), 0.0);
  // The recorded d column is what the controller received.
  EXPECT_DOUBLE_EQ(ra.record.measured_disturbances()(7, 0), a.disturbances[7](0));
}

TEST(Loop, ActuatorSaturationClipsTheHeldControl) {
  LinearPlant<double> plant(scalar(0), scalar(1));  // x' = u
  Ctrl c(0, 1, [](const Input&, Eigen::Ref<Vec> u) { u(0) = 1e6; });
  auto o = adastab::test::loop_options(0.1, 1.0);
  o.u_min = Vec::Constant(1, -2.0);
  o.u_max = Vec::Constant(1, 2.0);
  const auto res = SampledDataLoop<double>(plant, c, o).run();
  ASSERT_TRUE(res.completed());
  EXPECT_EQ(res.record.inputs().maxCoeff(), 2.0);
  EXPECT_NEAR(res.record.states()(10, 0), 2.0, 1e-14);
  EXPECT_NEAR(adastab::simulate::total_cost(res).E_u, 4.0, 1e-13);  // int 2^2 dt over 1 s
}

TEST(Loop, SensorsFeedTheControllerAndOutputsUseTheHeldControl) {
  // y = x + 10 u (D != 0): at t_k the output uses u(t_k^-).
  LinearPlant<double> plant(scalar(-1), scalar(1), scalar(1), scalar(1), scalar(10), scalar(0));
  plant.set_state(Vec::Constant(1, 1.0));
  Recording got;
  Ctrl c(0, 1,
         [&got](const Input& in, Eigen::Ref<Vec> u) {
           got.disturbances.push_back(in.disturbance);
           got.parameters.push_back(in.parameters);
           got.measurements.push_back(in.measurement);
           u(0) = 0.5 + in.time;
         },
         1, 2, 1);
  auto o = adastab::test::loop_options(0.1, 1.0);
  o.initial_control = Vec::Constant(1, 7.0);
  SampledDataLoop<double> loop(plant, c, o);
  loop.set_disturbance([](double t, Eigen::Ref<Vec> z) { z(0) = std::sin(t); })
      .set_disturbance_sensor([](double t, const CRef& x, const CRef& z, Eigen::Ref<Vec> d) { d(0) = 100 * z(0) + x(0) + t; })
      .set_parameter_sensor([](double t, const CRef& x, Eigen::Ref<Vec> g) { g << t, 2 * x(0); });
  const auto res = loop.run();
  ASSERT_TRUE(res.completed()) << res.message;
  const auto& rec = res.record;
  for (Eigen::Index k = 0; k < 10; ++k) {
    const double t = rec.time()(k), x = rec.states()(k, 0);
    EXPECT_DOUBLE_EQ(rec.disturbances()(k, 0), std::sin(t));
    EXPECT_DOUBLE_EQ(got.disturbances[k](0), 100 * std::sin(t) + x + t);
    EXPECT_DOUBLE_EQ(got.parameters[k](0), t);
    EXPECT_DOUBLE_EQ(got.parameters[k](1), 2 * x);
    const double u_before = k == 0 ? 7.0 : 0.5 + rec.time()(k - 1);
    EXPECT_NEAR(got.measurements[k](0), x + 10 * u_before, 1e-14);
    EXPECT_NEAR(rec.outputs()(k, 0), x + 10 * u_before, 1e-14);
  }
}

TEST(Loop, FirstOrderHoldIsExactForARampAndZeroOrderHoldIsNot) {
  // x' = -x + z, z = t, x(0) = 0: x(t) = t - 1 + e^{-t}.
  for (const auto hold : {DisturbanceHold::FirstOrder, DisturbanceHold::ZeroOrder}) {
    LinearPlant<double> plant(scalar(-1), Mat::Zero(1, 1), scalar(1));
    Ctrl c(0, 1, [](const Input&, Eigen::Ref<Vec> u) { u.setZero(); });
    auto o = adastab::test::loop_options(0.25, 5.0);
    o.disturbance_hold = hold;
    SampledDataLoop<double> loop(plant, c, o);
    loop.set_disturbance([](double t, Eigen::Ref<Vec> z) { z(0) = t; });
    const auto res = loop.run();
    ASSERT_TRUE(res.completed());
    const double exact = 5.0 - 1.0 + std::exp(-5.0);
    const double err = std::abs(res.record.states()(20, 0) - exact);
    if (hold == DisturbanceHold::FirstOrder) {
      EXPECT_LT(err, 1e-14 * exact);
    } else {
      EXPECT_GT(err, 0.1);  // lags by about h
    }
  }
}

TEST(Loop, ParameterChangeTakesEffectExactlyAtTs) {
  // x' = a x, a = -1 before Ts, -3 from Ts on; J_x(Ts) = x0^2 (1 - e^{-2 Ts}) / 2.
  for (const double Ts : {1.0, 1.03}) {  // on the grid and between samples
    LinearPlant<double> plant(scalar(-1), Mat::Zero(1, 1));
    plant.set_state(Vec::Constant(1, 2.0));
    Ctrl c(0, 1, [](const Input&, Eigen::Ref<Vec> u) { u.setZero(); });
    SampledDataLoop<double> loop(plant, c, adastab::test::loop_options(0.1, 2.0));
    loop.add_parameter_change(Ts, [](Plant<double>& p) { static_cast<LinearPlant<double>&>(p).set_A(scalar(-3)); },
                              "stiffness loss");
    const auto res = loop.run();
    ASSERT_TRUE(res.completed());
    ASSERT_EQ(res.events.size(), 1u);
    EXPECT_EQ(res.events[0].label, "stiffness loss");
    EXPECT_DOUBLE_EQ(res.events[0].time, Ts);
    const double xT = 2.0 * std::exp(-Ts) * std::exp(-3 * (2.0 - Ts));
    EXPECT_NEAR(res.record.states()(20, 0), xT, 1e-14);
    const double J_before = 4.0 * (-std::expm1(-2 * Ts)) / 2;
    const double xs = 2.0 * std::exp(-Ts);
    const double J_after = xs * xs * (-std::expm1(-6 * (2.0 - Ts))) / 6;
    const auto before = adastab::simulate::cost_between(res, 0.0, Ts);
    const auto after = adastab::simulate::cost_between(res, Ts, 2.0);
    EXPECT_NEAR(before.J_x, J_before, 1e-13 * J_before);
    EXPECT_NEAR(after.J_x, J_after, 1e-13 * J_after);
    // The sample before Ts still follows a = -1.
    EXPECT_NEAR(res.record.states()(10, 0), 2.0 * std::exp(-1.0) * (Ts > 1.0 ? 1.0 : std::exp(0.0)), 1e-14);
  }
}

TEST(Loop, StateResetTakesEffectExactlyAtTs) {
  Mat A(2, 2);
  A << 0, 1, -4, -0.4;
  const Vec x0 = (Vec(2) << 0.05, 0).finished();
  // On the grid: the trajectory after Ts repeats the one from 0.
  {
    LinearPlant<double> plant(A, Mat::Zero(2, 1));
    plant.set_state(x0);
    Ctrl c(0, 1, [](const Input&, Eigen::Ref<Vec> u) { u.setZero(); });
    SampledDataLoop<double> loop(plant, c, adastab::test::loop_options(0.1, 4.0));
    loop.add_state_reset(2.0, x0);
    const auto res = loop.run();
    ASSERT_TRUE(res.completed());
    // Row 20 (t = Ts) already shows the reset state x0.
    for (Eigen::Index k = 0; k < 20; ++k)
      EXPECT_LT((res.record.states().row(20 + k) - res.record.states().row(k)).norm(), 1e-15) << k;
    const Mat E = (2.0 * A).exp();
    EXPECT_LT((res.record.states().row(40).transpose() - E * x0).norm(), 1e-15);
    const auto first = adastab::simulate::cost_between(res, 0.0, 2.0), second = adastab::simulate::cost_between(res, 2.0, 4.0);
    EXPECT_NEAR(first.J_x, second.J_x, 1e-14);
    EXPECT_NEAR(res.events[0].state_cost, res.record.state_cost()(20), 1e-18);
  }
  // Between samples: x(2.1) = e^{0.05 A} x0.
  {
    LinearPlant<double> plant(A, Mat::Zero(2, 1));
    plant.set_state(x0);
    Ctrl c(0, 1, [](const Input&, Eigen::Ref<Vec> u) { u.setZero(); });
    SampledDataLoop<double> loop(plant, c, adastab::test::loop_options(0.1, 4.0));
    loop.add_state_reset(2.05, x0);
    const auto res = loop.run();
    const Mat E = (0.05 * A).exp();
    EXPECT_LT((res.record.states().row(21).transpose() - E * x0).norm(), 1e-15);
  }
}

TEST(Loop, EventsAddedOutOfOrderApplyInTimeOrder) {
  LinearPlant<double> plant(scalar(-1), Mat::Zero(1, 1));
  plant.set_state(Vec::Ones(1));
  Ctrl c(0, 1, [](const Input&, Eigen::Ref<Vec> u) { u.setZero(); });
  SampledDataLoop<double> loop(plant, c, adastab::test::loop_options(0.1, 1.0));
  loop.add_state_reset(0.7, Vec::Constant(1, 5.0), "late")
      .add_state_reset(0.25, Vec::Constant(1, 3.0), "early")
      .add_state_reset(0.7, Vec::Constant(1, 4.0), "late, second");  // same time: insertion order
  const auto res = loop.run();
  ASSERT_EQ(res.events.size(), 3u);
  EXPECT_EQ(res.events[0].label, "early");
  EXPECT_EQ(res.events[1].label, "late");
  EXPECT_EQ(res.events[2].label, "late, second");
  EXPECT_DOUBLE_EQ(res.record.states()(7, 0), 4.0);
  EXPECT_NEAR(res.record.states()(3, 0), 3.0 * std::exp(-0.05), 1e-15);
}

TEST(Loop, FinalPartialStepEndsExactlyAtEndTime) {
  LinearPlant<double> plant(scalar(-1), Mat::Zero(1, 1));
  plant.set_state(Vec::Ones(1));
  Ctrl c(0, 1, [](const Input&, Eigen::Ref<Vec> u) { u.setZero(); });
  SampledDataLoop<double> loop(plant, c, adastab::test::loop_options(0.1, 1.025));
  EXPECT_EQ(loop.steps(), 11);
  const auto res = loop.run();
  ASSERT_EQ(res.record.size(), 12);
  EXPECT_DOUBLE_EQ(res.record.time()(11), 1.025);
  EXPECT_NEAR(res.record.states()(11, 0), std::exp(-1.025), 1e-15);
}

TEST(Loop, DivergenceStopsWithThePartialRecordAndAStatus) {
  LinearPlant<double> plant(scalar(5), scalar(1));  // unstable, positive feedback
  plant.set_state(Vec::Ones(1));
  Ctrl c = Ctrl::state_feedback(scalar(-1));
  auto o = adastab::test::loop_options(0.01, 100.0);
  o.divergence_threshold = 1e3;
  const auto res = SampledDataLoop<double>(plant, c, o).run();
  EXPECT_EQ(res.status, SimulationStatus::Diverged);
  EXPECT_NE(res.message.find("divergence threshold"), std::string::npos) << res.message;
  EXPECT_LT(res.record.size(), 10001);
  EXPECT_GT(res.record.size(), 10);
  EXPECT_TRUE(res.record.table().allFinite());
  EXPECT_GT(std::abs(res.record.states()(res.record.size() - 1, 0)), 1e3);
  EXPECT_DOUBLE_EQ(res.stop_time, res.record.time()(res.record.size() - 1));
  std::printf("diverged: %s (%lld rows)\n", res.message.c_str(), static_cast<long long>(res.record.size()));
}

// An external stepping plant: x' = -x by an explicit formula, failing on request.
class FailingPlant final : public Plant<double> {
 public:
  enum class Mode { NaN, Numerical, Other };
  explicit FailingPlant(Mode mode) : Plant<double>(1, 1, 0, 1), mode_(mode) {}
  const char* name() const noexcept override { return "FailingPlant"; }

 protected:
  double do_advance(double t, double h, const ConstRef&, const ConstRef&, const ConstRef&, Eigen::Ref<Vector> x) override {
    if (t + h > 0.45) {
      if (mode_ == Mode::NaN) x(0) = std::nan("");
      if (mode_ == Mode::Numerical) throw adastab::NumericalError("implicit step did not converge", 1e-3, 50);
      if (mode_ == Mode::Other) throw std::runtime_error("mesh file missing");
      return 0.0;
    }
    x(0) *= std::exp(-h);
    return 0.0;
  }
  void do_output(double, const ConstRef& x, const ConstRef&, const ConstRef&, Eigen::Ref<Vector> y) const override { y = x; }

 private:
  Mode mode_;
};

TEST(Loop, FailuresStopWithAStatusAndKeepEveryFiniteRow) {
  const std::pair<FailingPlant::Mode, SimulationStatus> cases[] = {
      {FailingPlant::Mode::NaN, SimulationStatus::NonFiniteState},
      {FailingPlant::Mode::Numerical, SimulationStatus::IntegratorFailed},
      {FailingPlant::Mode::Other, SimulationStatus::PlantFailed}};
  for (const auto& [mode, status] : cases) {
    FailingPlant plant(mode);
    plant.set_state(Vec::Ones(1));
    Ctrl c(0, 1, [](const Input&, Eigen::Ref<Vec> u) { u.setZero(); });
    const auto res = SampledDataLoop<double>(plant, c, adastab::test::loop_options(0.1, 2.0)).run();
    EXPECT_EQ(res.status, status) << res.message;
    EXPECT_EQ(res.record.size(), 5);  // t = 0 .. 0.4; the step to 0.5 failed
    EXPECT_TRUE(res.record.table().allFinite());
    EXPECT_NEAR(res.stop_time, 0.4, 1e-15);
    EXPECT_FALSE(res.message.empty());
    std::printf("%s: %s\n", adastab::simulate::to_string(res.status), res.message.c_str());
  }
  // A controller that throws.
  LinearPlant<double> plant(scalar(-1), scalar(1));
  Ctrl c(0, 1, [](const Input& in, Eigen::Ref<Vec> u) {
    if (in.time > 0.25) throw std::runtime_error("lost sensor");
    u.setZero();
  });
  const auto res = SampledDataLoop<double>(plant, c, adastab::test::loop_options(0.1, 1.0)).run();
  EXPECT_EQ(res.status, SimulationStatus::ControllerFailed);
  EXPECT_EQ(res.record.size(), 4);
  EXPECT_NE(res.message.find("lost sensor"), std::string::npos);
}

TEST(Loop, SteppingIsAllocationFree) {
  std::mt19937 rng(2);
  const auto sys = adastab::test::mechanical_system<double>(20, 20, rng);  // the building's size
  const Mat Bz = adastab::test::random_gaussian<double>(40, 1, rng);
  LinearPlant<double> plant(sys.A, sys.B, Bz);
  plant.set_state(Vec::Ones(40));
  const Mat K = 0.1 * adastab::test::random_gaussian<double>(20, 40, rng);
  Ctrl c = Ctrl::state_feedback(K);
  auto o = adastab::test::loop_options(0.01, 2.0);
  o.state_noise_std = Vec::Constant(1, 1e-3);
  o.sensor_delay = true;
  SampledDataLoop<double> loop(plant, c, o);
  std::optional<adastab::test::AllocationScope> scope;
  long long allocations = -1;
  loop.set_disturbance([](double t, Eigen::Ref<Vec> z) { z(0) = std::sin(3 * t); });
  loop.set_observer([&](Eigen::Index k, double, const Vec&, const Vec&) {
    if (k == 1) scope.emplace();
    if (k == 199) {
      allocations = scope->allocations();
      scope.reset();
    }
  });
  const auto res = loop.run();
  ASSERT_TRUE(res.completed()) << res.message;
  EXPECT_EQ(allocations, 0);
}

TEST(Loop, BuildingSizedRunTiming) {
  // The building study's size: 40 states, 20 inputs, 1 disturbance, h = 0.01 s, 5000 steps.
  std::mt19937 rng(4);
  const auto sys = adastab::test::mechanical_system<double>(20, 20, rng);
  const Mat Bz = adastab::test::random_gaussian<double>(40, 1, rng);
  LinearPlant<double> plant(sys.A, sys.B, Bz);
  plant.set_state(Vec::Zero(40));
  Ctrl c = Ctrl::state_feedback(Mat::Zero(20, 40));  // the open plant is stable; the gain product is still computed
  SampledDataLoop<double> loop(plant, c, adastab::test::loop_options(0.01, 50.0));
  loop.set_disturbance([](double t, Eigen::Ref<Vec> z) { z(0) = std::sin(7 * t); });
  const auto start = std::chrono::steady_clock::now();
  const auto res = loop.run();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(res.completed()) << res.message;
  EXPECT_EQ(res.record.size(), 5001);
  std::printf("40-state plant, 5000 steps (setup included): %.3f s wall, %.1f us per step\n", s, 1e6 * s / 5000);
  EXPECT_LT(s, 30.0);  // generous: a shared, loaded machine
}

TEST(Loop, SetupPreconditions) {
  using adastab::DimensionError;
  using adastab::InvalidArgument;
  LinearPlant<double> plant(scalar(-1), scalar(1));
  Ctrl c(1, 1, [](const Input&, Eigen::Ref<Vec> u) { u.setZero(); });
  EXPECT_THROW(SampledDataLoop<double>(plant, c, adastab::test::loop_options(0.0, 1.0)), InvalidArgument);
  EXPECT_THROW(SampledDataLoop<double>(plant, c, adastab::test::loop_options(-0.1, 1.0)), InvalidArgument);
  EXPECT_THROW(SampledDataLoop<double>(plant, c, adastab::test::loop_options(0.1, 0.0)), InvalidArgument);
  auto o = adastab::test::loop_options(0.1, 1.0);
  o.u_min = Vec::Constant(1, 1.0), o.u_max = Vec::Constant(1, -1.0);
  EXPECT_THROW(SampledDataLoop<double>(plant, c, o), InvalidArgument);
  o = adastab::test::loop_options(0.1, 1.0);
  o.u_max = Vec::Ones(2);
  EXPECT_THROW(SampledDataLoop<double>(plant, c, o), DimensionError);
  o = adastab::test::loop_options(0.1, 1.0);
  o.state_noise_std = Vec::Ones(3);
  EXPECT_THROW(SampledDataLoop<double>(plant, c, o), DimensionError);
  o.state_noise_std = Vec::Constant(1, -1.0);
  EXPECT_THROW(SampledDataLoop<double>(plant, c, o), InvalidArgument);
  o = adastab::test::loop_options(0.1, 1.0);
  o.Q = Mat::Identity(2, 2);
  EXPECT_THROW(SampledDataLoop<double>(plant, c, o), DimensionError);
  o = adastab::test::loop_options(0.1, 1.0);
  o.Q = -Mat::Identity(1, 1);
  EXPECT_THROW(SampledDataLoop<double>(plant, c, o).run(), InvalidArgument);
  o = adastab::test::loop_options(0.1, 1.0);
  o.divergence_threshold = 0;
  EXPECT_THROW(SampledDataLoop<double>(plant, c, o), InvalidArgument);
  Ctrl wrong_m(1, 2, [](const Input&, Eigen::Ref<Vec> u) { u.setZero(); });
  EXPECT_THROW(SampledDataLoop<double>(plant, wrong_m, adastab::test::loop_options(0.1, 1.0)), DimensionError);
  Ctrl wrong_n(3, 1, [](const Input&, Eigen::Ref<Vec> u) { u.setZero(); });
  EXPECT_THROW(SampledDataLoop<double>(plant, wrong_n, adastab::test::loop_options(0.1, 1.0)).run(), DimensionError);
  Ctrl needs_params(1, 1, [](const Input&, Eigen::Ref<Vec> u) { u.setZero(); }, 0, 2);
  EXPECT_THROW(SampledDataLoop<double>(plant, needs_params, adastab::test::loop_options(0.1, 1.0)).run(), InvalidArgument);
  Ctrl needs_dist(1, 1, [](const Input&, Eigen::Ref<Vec> u) { u.setZero(); }, 2);
  EXPECT_THROW(SampledDataLoop<double>(plant, needs_dist, adastab::test::loop_options(0.1, 1.0)).run(), DimensionError);
  Ctrl needs_y(0, 1, [](const Input&, Eigen::Ref<Vec> u) { u.setZero(); }, 0, 0, 4);
  EXPECT_THROW(SampledDataLoop<double>(plant, needs_y, adastab::test::loop_options(0.1, 1.0)).run(), DimensionError);
  LinearPlant<double> disturbed(scalar(-1), scalar(1), scalar(1));
  EXPECT_THROW(SampledDataLoop<double>(disturbed, c, adastab::test::loop_options(0.1, 1.0)).run(), InvalidArgument);
  SampledDataLoop<double> loop(plant, c, adastab::test::loop_options(0.1, 1.0));
  EXPECT_THROW(loop.add_state_reset(2.0, Vec::Ones(1)), InvalidArgument);
  EXPECT_THROW(loop.add_state_reset(0.5, Vec::Ones(2)), DimensionError);
  EXPECT_THROW(loop.add_state_reset(0.5, Vec::Constant(1, std::nan(""))), InvalidArgument);
  EXPECT_THROW(loop.add_parameter_change(0.5, {}), InvalidArgument);
  EXPECT_THROW(Ctrl(1, 1, Ctrl::Law()), InvalidArgument);
}
}  // namespace
