// tune::match_effort / control_effort_l2: recovery of a known rho on a
// scalar LQR loop whose effort is in closed form, bracket expansion both
// ways, unreachable targets, non-convergence reporting, and every
// precondition. (Header-only and Eigen-light on purpose: no Riccati solver.)
#include "adastab/tune/effort_matching.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {
using adastab::tune::control_effort_l2;
using adastab::tune::ControlEffortL2;
using adastab::tune::match_effort;
using Opts = adastab::tune::EffortMatchingOptions<double>;
using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;

template <typename E, typename F>
void expect_throw_naming(F&& f, const std::string& name) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one naming " << name;
  } catch (const E& e) {
    EXPECT_EQ(e.argument(), name) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

// Scalar discrete plant x+ = a x + b u, cost sum q x^2 + rho r0 u^2, u = -K x:
// DARE in closed form, and ||u||_2 = |K x0| sqrt(h / (1 - acl^2)) (geometric series).
struct ScalarLoop {
  double a = 1.08, b = 0.4, q = 1.0, r0 = 0.5, h = 0.01, x0 = 2.0;
  double gain(double rho) const {
    const double r = rho * r0;
    const double c1 = r * (1 - a * a) - q * b * b;
    const double P = (-c1 + std::sqrt(c1 * c1 + 4 * b * b * q * r)) / (2 * b * b);
    return a * b * P / (r + b * b * P);
  }
  double effort(double rho) const {
    const double K = gain(rho), acl = a - b * K;
    return std::abs(K * x0) * std::sqrt(h / (1 - acl * acl));
  }
  // The same by simulating the loop and measuring the held control.
  double simulated_effort(double rho, int steps = 20000) const {
    const double K = gain(rho);
    Mat U(1, steps);
    double x = x0;
    for (int k = 0; k < steps; ++k) {
      U(0, k) = -K * x;
      x = a * x + b * U(0, k);
    }
    return control_effort_l2(U, h);
  }
  // rho -> inf: the minimum-energy stabilising law (acl = 1/a) still spends this.
  double effort_limit() const {
    const double K = (a - 1 / a) / b, acl = 1 / a;
    return std::abs(K * x0) * std::sqrt(h / (1 - acl * acl));
  }
};

TEST(ControlEffortL2, ExactNormOfHeldSignal) {
  Mat U(2, 4);
  U << 1, 1, 1, 1, 2, 2, 2, 2;  // constant (1, 2) for 4 samples
  EXPECT_NEAR(control_effort_l2(U, 0.25), std::sqrt(1.0 * 5.0), 1e-15);  // T = 1 s, ||c||^2 = 5
  std::vector<Vec> v(4, Vec::Ones(2));
  v[3](1) = 3.0;
  EXPECT_NEAR(control_effort_l2(v, 0.5), std::sqrt(0.5 * (2 + 2 + 2 + 10)), 1e-15);
  ControlEffortL2<double> acc(0.5);
  for (const auto& u : v) acc.add(u);
  EXPECT_NEAR(acc.value(), control_effort_l2(v, 0.5), 1e-15);
  EXPECT_EQ(acc.samples(), 4);
  acc.reset();
  EXPECT_EQ(acc.value(), 0.0);
  EXPECT_EQ(control_effort_l2(Mat(2, 0), 0.1), 0.0);
  // A simulated loop against the closed-form geometric series.
  ScalarLoop s;
  EXPECT_NEAR(s.simulated_effort(2.0), s.effort(2.0), 1e-12 * s.effort(2.0));
}

TEST(MatchEffort, RecoversKnownRhoFromAboveAndBelow) {
  ScalarLoop s;
  const double rho_star = 3.7;
  const double target = s.effort(rho_star);
  for (double start : {1e-3, 1.0, 1e4}) {
    Opts o;
    o.rho_initial = start;
    o.relative_tolerance = 1e-10;
    auto r = match_effort([&](double rho) { return s.effort(rho); }, target, o);
    std::printf("start %g: rho = %.12g (true %.12g), effort rel err %.1e, %d expansions, %d bisections, %d calls\n",
                start, r.rho, rho_star, std::abs(r.effort - target) / target, r.expansions, r.iterations,
                r.evaluations);
    EXPECT_TRUE(r.converged);
    EXPECT_LE(std::abs(r.effort - target), 1e-10 * target);
    EXPECT_NEAR(r.rho, rho_star, 1e-7 * rho_star);
    EXPECT_EQ(r.target, target);
    EXPECT_LE(r.bracket.first, r.rho);
    EXPECT_GE(r.bracket.second, r.rho);
    EXPECT_EQ(r.evaluations, 1 + r.expansions + r.iterations);
  }
  // A practical tolerance needs few simulations.
  auto r = match_effort([&](double rho) { return s.simulated_effort(rho); }, target);
  std::printf("simulated loop, default tolerance 1e-3: rho = %.6g, %d calls\n", r.rho, r.evaluations);
  EXPECT_TRUE(r.converged);
  EXPECT_LE(std::abs(r.effort - target), 1e-3 * target);
  EXPECT_LE(r.evaluations, 16);
}

TEST(MatchEffort, UnreachableTargetThrowsNumericalError) {
  ScalarLoop s;
  // Below what any stabilising law of the unstable plant spends.
  const double target = 0.5 * s.effort_limit();
  try {
    match_effort([&](double rho) { return s.effort(rho); }, target);
    ADD_FAILURE() << "no exception";
  } catch (const adastab::NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("not bracketed"), std::string::npos) << e.what();
    EXPECT_EQ(e.iterations(), 30);
  }
  // Expansion cap 0: only the first point is evaluated.
  Opts o;
  o.max_bracket_expansions = 0;
  EXPECT_THROW(match_effort([&](double rho) { return s.effort(rho); }, s.effort(50.0), o), adastab::NumericalError);
}

TEST(MatchEffort, JumpAcrossTargetReportsNonConvergence) {
  int calls = 0;
  auto step = [&](double rho) {
    ++calls;
    return rho < 2.0 ? 3.0 : 1.0;
  };
  auto r = match_effort(step, 2.0);
  EXPECT_FALSE(r.converged);
  EXPECT_LT(r.bracket.first, 2.0);
  EXPECT_GE(r.bracket.second, 2.0);
  EXPECT_LE(r.bracket.second / r.bracket.first - 1, 1e-14);
  EXPECT_LT(r.iterations, 100);  // stopped because the bracket collapsed
  EXPECT_EQ(calls, r.evaluations);
  // Iteration cap with a tight tolerance.
  ScalarLoop s;
  Opts o;
  o.max_iterations = 2;
  o.relative_tolerance = 1e-12;
  auto rc = match_effort([&](double rho) { return s.effort(rho); }, s.effort(3.7), o);
  EXPECT_FALSE(rc.converged);
  EXPECT_EQ(rc.iterations, 2);
  EXPECT_LT(rc.bracket.first, rc.bracket.second);
}

TEST(MatchEffort, FirstGuessThatMatchesStopsImmediately) {
  auto r = match_effort([](double rho) { return 1.0 / rho; }, 1.0);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.evaluations, 1);
  EXPECT_EQ(r.rho, 1.0);
}

TEST(MatchEffortPreconditions, EveryArgumentIsNamed) {
  using adastab::InvalidArgument;
  auto f = [](double rho) { return 1.0 / rho; };
  expect_throw_naming<InvalidArgument>([&] { match_effort(f, 0.0); }, "target");
  expect_throw_naming<InvalidArgument>([&] { match_effort(f, std::nan("")); }, "target");
  auto bad = [&](auto change, const char* name) {
    Opts o;
    change(o);
    expect_throw_naming<InvalidArgument>([&] { match_effort(f, 2.0, o); }, name);
  };
  bad([](Opts& o) { o.rho_initial = 0; }, "options.rho_initial");
  bad([](Opts& o) { o.rho_initial = HUGE_VAL; }, "options.rho_initial");
  bad([](Opts& o) { o.bracket_factor = 1.0; }, "options.bracket_factor");
  bad([](Opts& o) { o.max_bracket_expansions = -1; }, "options.max_bracket_expansions");
  bad([](Opts& o) { o.relative_tolerance = 0; }, "options.relative_tolerance");
  bad([](Opts& o) { o.relative_tolerance = 1; }, "options.relative_tolerance");
  bad([](Opts& o) { o.max_iterations = 0; }, "options.max_iterations");
  EXPECT_THROW(match_effort([](double) { return std::nan(""); }, 1.0), adastab::NumericalError);
  EXPECT_THROW(match_effort([](double) { return -1.0; }, 1.0), adastab::NumericalError);
  expect_throw_naming<InvalidArgument>([] { control_effort_l2(Mat(Mat::Ones(1, 2)), 0.0); }, "h");
  Mat un = Mat::Ones(1, 2);
  un(0, 1) = std::nan("");
  expect_throw_naming<InvalidArgument>([&] { control_effort_l2(un, 0.1); }, "u_samples");
  expect_throw_naming<InvalidArgument>([] { ControlEffortL2<double> a(-1.0); }, "h");
}

}  // namespace
