// NonlinearPlant / CvodeIntegrator (simulate/nonlinear_plant.hpp,
// simulate/cvode_integrator.hpp): CVODE on a linear plant against the exact
// LinearPlant step, the tolerance study on a stiff stick-slip plant with the
// friction law of Eq. (5.1) (tightening rtol/atol 100x changes J_x by less
// than the stated tolerance), the analytic Jacobian, the error paths (CVODE
// flags, exceptions from f, non-finite f) and the option preconditions.
#include "adastab/simulate/nonlinear_plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "adastab/simulate/function_controller.hpp"
#include "adastab/simulate/linear_plant.hpp"
#include "adastab/simulate/loop.hpp"
#include "adastab/simulate/metrics.hpp"
#include "support/random_systems.hpp"

namespace {
// CVODE's CV_TOO_MUCH_WORK (cvode.h; SUNDIALS is private to the library, its
// headers are not included by adastab's).
constexpr int kCvTooMuchWork = -1;
using adastab::simulate::CvodeError;
using adastab::simulate::CvodeIntegrator;
using adastab::simulate::CvodeOptions;
using adastab::simulate::LinearPlant;
using adastab::simulate::NonlinearPlant;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using CRef = Eigen::Ref<const Vec>;

CvodeOptions tolerances(double rtol, double atol) {
  CvodeOptions o;
  o.relative_tolerance = rtol;
  o.absolute_tolerance = atol;
  return o;
}

TEST(NonlinearPlant, CvodeOnALinearPlantAgreesWithTheExactStep) {
  std::mt19937 rng(5);
  const auto sys = adastab::test::mechanical_system<double>(3, 1, rng);
  const Mat A = sys.A, B = sys.B;
  const Mat Bz = adastab::test::random_gaussian<double>(6, 1, rng);
  const Mat Q = adastab::test::random_spd<double>(6, rng);
  LinearPlant<double> exact(A, B, Bz);
  NonlinearPlant<double> cv(6, 1, 1,
                            [&](double, const CRef& x, const CRef& u, const CRef& z, Eigen::Ref<Vec> dx) {
                              dx.noalias() = A * x + B * u + Bz * z;
                            },
                            tolerances(1e-10, 1e-12));
  exact.set_cost_weights(Q, Mat::Identity(1, 1));
  cv.set_cost_weights(Q, Mat::Identity(1, 1));
  const Vec x0 = adastab::test::random_gaussian<double>(6, 1, rng);
  exact.set_state(x0);
  cv.set_state(x0);
  const double h = 0.05;
  double Je = 0, Jc = 0;
  Vec z0 = Vec::Zero(1);
  for (int k = 0; k < 100; ++k) {
    const Vec u = adastab::test::random_gaussian<double>(1, 1, rng);
    const Vec z1 = adastab::test::random_gaussian<double>(1, 1, rng);
    Je += exact.advance(k * h, h, u, z0, z1).state_cost;
    Jc += cv.advance(k * h, h, u, z0, z1).state_cost;
    z0 = z1;
  }
  const double ex = (cv.state() - exact.state()).norm() / exact.state().norm();
  const double ej = std::abs(Jc - Je) / Je;
  std::printf("CVODE (rtol 1e-10) vs exact: relative error x(5 s) %.2e, J_x %.2e; %ld steps, %ld f evals\n", ex, ej,
              cv.integrator_stats().steps, cv.integrator_stats().rhs_evaluations);
  EXPECT_LT(ex, 1e-7);
  EXPECT_LT(ej, 1e-7);
}

// Stick-slip: a body (inertia I) driven through a torsion spring k, damper c
// by a top drive at speed W, with the friction torque of Eq. (5.1) on the
// body (stick band w_c = 1e-4 rad/s: stiff). State [e, w], e = W t - phi.
struct StickSlip {
  double I = 1, k = 10, c = 0.1, W = 1, Tc = 1, Tb = 2, cv = 2, fT = 0.05, wc = 1e-4;
  double friction(double w) const {
    if (std::abs(w) >= wc) return (Tc + (Tb - Tc) * std::exp(-cv * std::abs(w))) * (w > 0 ? 1 : -1) + fT * w;
    return (w / wc) * (Tc + (Tb - Tc) * std::exp(-cv * wc) + fT * wc);
  }
  double dfriction(double w) const {
    if (std::abs(w) >= wc) return -cv * (Tb - Tc) * std::exp(-cv * std::abs(w)) + fT;
    return (Tc + (Tb - Tc) * std::exp(-cv * wc) + fT * wc) / wc;
  }
  void f(const CRef& x, const CRef& u, Eigen::Ref<Vec> dx) const {
    dx(0) = W - x(1);
    dx(1) = (k * x(0) + c * (W - x(1)) - friction(x(1)) + u(0)) / I;
  }
};

double stick_slip_cost(const CvodeOptions& o, bool analytic_jacobian, Vec* final_state = nullptr,
                       long* jac_rhs_evals = nullptr, long* jac_calls = nullptr) {
  const StickSlip s;
  NonlinearPlant<double> plant(
      2, 1, 0, [s](double, const CRef& x, const CRef& u, const CRef&, Eigen::Ref<Vec> dx) { s.f(x, u, dx); }, o);
  long calls = 0;
  if (analytic_jacobian)
    plant.set_jacobian([s, &calls](double, const CRef& x, const CRef&, const CRef&, Eigen::Ref<Mat> J) {
      ++calls;
      J << 0, -1, s.k / s.I, (-s.c - s.dfriction(x(1))) / s.I;
    });
  plant.set_cost_weights(Mat::Identity(2, 2), Mat::Identity(1, 1));
  plant.set_state(Vec::Zero(2));  // starts stuck: w = 0
  const double h = 0.005;
  double J = 0;
  const Vec u = Vec::Zero(1), z = Vec::Zero(0);
  for (int k = 0; k < 1000; ++k) J += plant.advance(k * h, h, u, z, z).state_cost;  // 5 s: several stick-slip cycles
  if (final_state) *final_state = plant.state();
  if (jac_rhs_evals) *jac_rhs_evals = plant.integrator_stats().jacobian_rhs_evaluations;
  if (jac_calls) *jac_calls = calls;
  return J;
}

TEST(NonlinearPlant, TighteningTolerancesOnAStiffStickSlipPlantChangesJxLittle) {
  Vec x6, x8, x10;
  const double J6 = stick_slip_cost(tolerances(1e-6, 1e-8), false, &x6);
  const double J8 = stick_slip_cost(tolerances(1e-8, 1e-10), false, &x8);
  const double J10 = stick_slip_cost(tolerances(1e-10, 1e-12), false, &x10);
  std::printf("stick-slip J_x(5 s): rtol 1e-6 %.12g, 1e-8 %.12g, 1e-10 %.12g\n", J6, J8, J10);
  std::printf("relative change 1e-6 -> 1e-8: %.2e, 1e-8 -> 1e-10: %.2e; state change 1e-8 -> 1e-10: %.2e\n",
              std::abs(J6 - J8) / J8, std::abs(J8 - J10) / J10, (x8 - x10).norm() / x10.norm());
  // Stated tolerance (docs/simulation.md): from the default rtol 1e-8 to 1e-10
  // the metric moves by < 1e-6 relative; from 1e-6 to 1e-8 by < 1e-5.
  EXPECT_LT(std::abs(J8 - J10) / J10, 1e-6);
  EXPECT_LT(std::abs(J6 - J8) / J8, 1e-5);
  EXPECT_GT(J8, 0);
}

TEST(NonlinearPlant, AnalyticJacobianGivesTheSameTrajectory) {
  Vec xd, xa;
  long dq_evals = 0, an_evals = 0, an_calls = 0;
  const double Jd = stick_slip_cost(tolerances(1e-8, 1e-10), false, &xd, &dq_evals);
  const double Ja = stick_slip_cost(tolerances(1e-8, 1e-10), true, &xa, &an_evals, &an_calls);
  std::printf("stick-slip 5 s: difference-quotient Jacobian %ld f evals; analytic Jacobian %ld calls, %ld f evals\n",
              dq_evals, an_calls, an_evals);
  EXPECT_LT(std::abs(Jd - Ja) / Jd, 1e-6);
  EXPECT_LT((xd - xa).norm(), 1e-5 * (1 + xd.norm()));
  EXPECT_GT(dq_evals, 0);
  EXPECT_GT(an_calls, 0);
  EXPECT_EQ(an_evals, 0);
}

TEST(NonlinearPlant, InTheLoopWithAnEventItMatchesTheExactLinearLoop) {
  // x' = A x + B u + Bz z under u = -K x, z = sin t (first-order held), A
  // switching at Ts = 1.23 (between samples) and a state reset at 2.0.
  Mat A(2, 2), A2(2, 2);
  A << 0, 1, -4, -0.2;
  A2 << 0, 1, -1, -0.2;
  const Mat B = (Mat(2, 1) << 0, 1).finished(), Bz = (Mat(2, 1) << 0, 0.5).finished();
  const Mat K = (Mat(1, 2) << 1.0, 0.8).finished();
  const Vec x0 = (Vec(2) << 0.3, 0).finished();
  auto run = [&](adastab::simulate::Plant<double>& plant, std::function<void(adastab::simulate::Plant<double>&)> change) {
    plant.set_state(x0);
    auto c = adastab::simulate::FunctionController<double>::state_feedback(K);
    adastab::simulate::LoopOptions<double> o;
    o.sample_time = 0.01, o.end_time = 3.0, o.show_progress = false;
    adastab::simulate::SampledDataLoop<double> loop(plant, c, o);
    loop.set_disturbance([](double t, Eigen::Ref<Vec> z) { z(0) = std::sin(t); });
    loop.add_parameter_change(1.23, change).add_state_reset(2.0, x0);
    return loop.run();
  };
  LinearPlant<double> exact(A, B, Bz);
  const auto re = run(exact, [&](adastab::simulate::Plant<double>& p) { static_cast<LinearPlant<double>&>(p).set_A(A2); });
  // z enters f as the loop's first-order hold, as in the exact plant.
  auto f_of = [&](const Mat& Am) {
    return [Am, B, Bz](double, const CRef& x, const CRef& u, const CRef& z, Eigen::Ref<Vec> dx) {
      dx.noalias() = Am * x + B * u + Bz * z;
    };
  };
  NonlinearPlant<double> cv(2, 1, 1, f_of(A), tolerances(1e-10, 1e-12));
  const auto rc = run(cv, [&](adastab::simulate::Plant<double>& p) { static_cast<NonlinearPlant<double>&>(p).set_dynamics(f_of(A2)); });
  ASSERT_TRUE(re.completed() && rc.completed()) << re.message << rc.message;
  const double dx = (rc.record.states() - re.record.states()).cwiseAbs().maxCoeff();
  const auto te = adastab::simulate::total_cost(re), tc = adastab::simulate::total_cost(rc);
  const auto be = adastab::simulate::cost_between(re, 0.0, 1.23), bc = adastab::simulate::cost_between(rc, 0.0, 1.23);
  std::printf("loop CVODE vs exact: max |dx| %.2e, J %.12g vs %.12g, J(0, Ts) %.12g vs %.12g\n", dx, tc.J, te.J, bc.J,
              be.J);
  EXPECT_LT(dx, 1e-8);
  EXPECT_NEAR(tc.J, te.J, 1e-7 * te.J);
  EXPECT_NEAR(bc.J, be.J, 1e-7 * be.J);
}

TEST(NonlinearPlant, OutputFunctionAndDerivative) {
  NonlinearPlant<double> plant(
      1, 1, 1, 2, [](double, const CRef& x, const CRef& u, const CRef& z, Eigen::Ref<Vec> dx) { dx(0) = -x(0) + u(0) + z(0); },
      [](double t, const CRef& x, const CRef& u, const CRef& z, Eigen::Ref<Vec> y) {
        y(0) = x(0);
        y(1) = t + u(0) + z(0);
      });
  plant.set_state(Vec::Constant(1, 2.0));
  Vec y(2), dx(1);
  plant.output(3.0, Vec::Constant(1, 1.0), Vec::Constant(1, 0.5), y);
  EXPECT_DOUBLE_EQ(y(0), 2.0);
  EXPECT_DOUBLE_EQ(y(1), 4.5);
  plant.derivative(0.0, plant.state(), Vec::Constant(1, 1.0), Vec::Constant(1, 0.5), dx);
  EXPECT_DOUBLE_EQ(dx(0), -0.5);
  EXPECT_FALSE(plant.is_linear());
  // x' = -x + u with u = 1 held, z ramping 0 -> 1 over h = 1 (first-order hold):
  // x(1) = x0 e^-1 + (1 - e^-1) + int_0^1 e^{-(1-s)} s ds = ... + e^-1.
  plant.advance(0.0, 1.0, Vec::Constant(1, 1.0), Vec::Zero(1), Vec::Ones(1));
  const double e1 = std::exp(-1.0);
  EXPECT_NEAR(plant.state()(0), 2.0 * e1 + (1 - e1) + e1, 1e-7);
}

TEST(CvodeIntegrator, ExponentialDecayAndRestart) {
  CvodeIntegrator integ(1, [](double, const Eigen::Ref<const Vec>& y, Eigen::Ref<Vec> dy) { dy = -y; },
                        tolerances(1e-10, 1e-14));
  Vec y(1);
  integ.reinit(0.0, Vec::Ones(1));
  integ.integrate_to(1.0, y);
  EXPECT_NEAR(y(0), std::exp(-1.0), 1e-8);
  integ.integrate_to(2.0, y);  // continues without restart
  EXPECT_NEAR(y(0), std::exp(-2.0), 1e-8);
  integ.reinit(5.0, Vec::Constant(1, 3.0));
  integ.integrate_to(5.5, y);
  EXPECT_NEAR(y(0), 3.0 * std::exp(-0.5), 1e-8);
  EXPECT_THROW(integ.integrate_to(5.5, y), adastab::InvalidArgument);  // not after the current time
  EXPECT_THROW(integ.reinit(0.0, Vec::Ones(2)), adastab::DimensionError);
  EXPECT_THROW(integ.reinit(0.0, Vec::Constant(1, std::nan(""))), adastab::InvalidArgument);
}

TEST(CvodeIntegrator, FailuresCarryTheCvodeFlag) {
  // Too many steps: CV_TOO_MUCH_WORK.
  CvodeOptions few = tolerances(1e-10, 1e-12);
  few.max_steps = 5;
  CvodeIntegrator osc(2,
                      [](double, const Eigen::Ref<const Vec>& y, Eigen::Ref<Vec> dy) {
                        dy(0) = y(1);
                        dy(1) = -1e4 * y(0);
                      },
                      few);
  Vec y(2);
  osc.reinit(0.0, Vec::Ones(2));
  try {
    osc.integrate_to(10.0, y);
    FAIL() << "expected CvodeError";
  } catch (const CvodeError& e) {
    EXPECT_EQ(e.flag(), kCvTooMuchWork);
    EXPECT_NE(std::string(e.what()).find("CV_TOO_MUCH_WORK"), std::string::npos) << e.what();
  }
  // A right-hand side that is never finite: a negative flag, never NaN output.
  CvodeIntegrator bad(1, [](double, const Eigen::Ref<const Vec>&, Eigen::Ref<Vec> dy) { dy(0) = std::nan(""); });
  bad.reinit(0.0, Vec::Ones(1));
  try {
    bad.integrate_to(1.0, y.head(1));
    FAIL() << "expected CvodeError";
  } catch (const CvodeError& e) {
    EXPECT_LT(e.flag(), 0);
    std::printf("non-finite f: %s\n", e.what());
  }
  // An exception from f reaches the caller unchanged.
  CvodeIntegrator thrower(
      1, [](double t, const Eigen::Ref<const Vec>&, Eigen::Ref<Vec> dy) {
        if (t > 0.5) throw std::runtime_error("model evaluation failed");
        dy(0) = 1;
      });
  thrower.reinit(0.0, Vec::Zero(1));
  EXPECT_THROW(
      {
        try {
          thrower.integrate_to(1.0, y.head(1));
        } catch (const std::runtime_error& e) {
          EXPECT_STREQ(e.what(), "model evaluation failed");
          throw;
        }
      },
      std::runtime_error);
}

TEST(CvodeIntegrator, OptionPreconditions) {
  auto f = [](double, const Eigen::Ref<const Vec>& y, Eigen::Ref<Vec> dy) { dy = -y; };
  using adastab::DimensionError;
  using adastab::InvalidArgument;
  EXPECT_THROW(CvodeIntegrator(0, f), DimensionError);
  EXPECT_THROW(CvodeIntegrator(1, CvodeIntegrator::Rhs()), InvalidArgument);
  CvodeOptions o;
  o.relative_tolerance = -1;
  EXPECT_THROW(CvodeIntegrator(1, f, o), InvalidArgument);
  o = CvodeOptions();
  o.relative_tolerance = 0, o.absolute_tolerance = 0;
  EXPECT_THROW(CvodeIntegrator(1, f, o), InvalidArgument);
  o = CvodeOptions();
  o.absolute_tolerances = Vec::Ones(2);
  EXPECT_THROW(CvodeIntegrator(1, f, o), DimensionError);
  o.absolute_tolerances = Vec::Constant(1, -1.0);
  EXPECT_THROW(CvodeIntegrator(1, f, o), InvalidArgument);
  o = CvodeOptions();
  o.max_steps = 0;
  EXPECT_THROW(CvodeIntegrator(1, f, o), InvalidArgument);
  o = CvodeOptions();
  o.max_order = 6;
  EXPECT_THROW(CvodeIntegrator(1, f, o), InvalidArgument);
  o = CvodeOptions();
  o.max_step = std::nan("");
  EXPECT_THROW(CvodeIntegrator(1, f, o), InvalidArgument);
  o = CvodeOptions();
  o.initial_step = -1;
  EXPECT_THROW(CvodeIntegrator(1, f, o), InvalidArgument);
  EXPECT_THROW(NonlinearPlant<double>(1, 0, 0, NonlinearPlant<double>::Dynamics()), InvalidArgument);
  EXPECT_THROW(NonlinearPlant<double>(0, 0, 0, [](double, const CRef&, const CRef&, const CRef&, Eigen::Ref<Vec>) {}),
               DimensionError);
  NonlinearPlant<double> p(1, 0, 0, [](double, const CRef& x, const CRef&, const CRef&, Eigen::Ref<Vec> dx) { dx = -x; });
  EXPECT_THROW(p.set_cost_absolute_tolerance(0.0), InvalidArgument);
  o = CvodeOptions();
  o.absolute_tolerances = Vec::Ones(3);
  EXPECT_THROW(p.set_options(o), DimensionError);
}
}  // namespace
