// Passive (constant) semi-active control, Sec. 5.3 comparative control 1
// (u0 = 1, maximal damping): the law, the cost it achieves against an exact
// simulation of the closed loop, Assumption 3.5 (including the thesis' beam
// positions, whose mode 5 no damper reaches), preconditions and the
// allocation-free update.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
#include "support/allocation_counter.hpp"  // counts every allocation of the process

#include "adastab/baseline/passive.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "adastab/linalg/lyapunov.hpp"
#include "baseline/beam_test_support.hpp"

namespace {
using adastab::baseline::Passive;
using adastab::baseline::PassiveOptions;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using Ctrl = Passive<double>;

const std::vector<double> kPositions{0.13, 0.37, 0.58, 0.81};

TEST(Passive, ReturnsTheConstantControl) {
  const auto b = adastab::test::semi_active_beam(5, kPositions);
  const Vec u0 = Vec::Ones(4);  // Sec. 5.3: maximal constant control
  Ctrl c(b.A, b.B, b.Bz, b.umin, b.umax, u0);
  EXPECT_STREQ(c.name(), "Passive");
  EXPECT_EQ(c.base_control(), u0);
  EXPECT_EQ(c.base_control_normalised(), u0);
  std::mt19937 rng(2);
  std::normal_distribution<double> d(0.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    Vec x(10);
    for (int i = 0; i < 10; ++i) x(i) = d(rng);
    EXPECT_EQ(c.update(Ctrl::Input(0.1 * k, x)), u0);
  }
  EXPECT_EQ(c.diagnostics().updates, 20);
  EXPECT_FALSE(c.diagnostics().fallback_active);
  // Physical units: a box [c_min, c_max] and u0 inside; the normalised value by Eq. (3.70).
  Vec lo = Vec::Constant(4, 8e3), hi = Vec::Constant(4, 8e5), u = Vec::Constant(4, 2e5);
  // u_j = c_j [N s/m]: A is the undamped beam, B_j per unit damping coefficient.
  std::vector<Mat> Bp;
  Mat Ap = b.A;
  for (const Mat& Bj : b.B) {
    Bp.push_back(Bj / b.c_half());
    Ap += b.zero_force_u() * Bj;
  }
  Ctrl cp(Ap, Bp, b.Bz, lo, hi, u);
  EXPECT_NEAR(cp.base_control_normalised()(0), (2 * 2e5 - 8.08e5) / 7.92e5, 1e-14);
}

// The cost of the passive loop, int x'Qx, equals x0' P x0 of the Lyapunov
// equation of A + sum u0_j B_j -- the quantity optimal_passive minimises.
TEST(Passive, ClosedLoopCostMatchesLyapunov) {
  const auto b = adastab::test::semi_active_beam(3, {0.3, 0.7});
  const Vec u0 = (Vec(2) << 0.5, -0.2).finished();
  Ctrl c(b.A, b.B, b.Bz, b.umin, b.umax, u0);
  Mat A0 = b.A;
  for (int j = 0; j < 2; ++j) A0 += u0(j) * b.B[static_cast<std::size_t>(j)];
  Vec x = Vec::Zero(6);
  x.head(3) << -0.1, 0.03, 0.01;
  const double J = x.dot(adastab::linalg::solve_lyapunov(A0, b.Q) * x);
  const double h = 0.02;
  double Jsim = 0;
  for (int k = 0; k < 20000; ++k) {  // trapezoid on exact ZOH steps; the loop is LTI
    const Vec u = c.update(Ctrl::Input(k * h, x));
    Mat Acl = b.A;
    for (int j = 0; j < 2; ++j) Acl += u(j) * b.B[static_cast<std::size_t>(j)];
    const Vec x1 = (Acl * h).exp() * x;
    Jsim += h / 2 * (x.dot(b.Q * x) + x1.dot(b.Q * x1));
    x = x1;
  }
  std::printf("passive cost: Lyapunov %.10g, simulated %.10g\n", J, Jsim);
  EXPECT_NEAR(Jsim, J, 1e-4 * J);
}

TEST(Passive, AssumptionThreeFive) {
  // docs/interpretations.md#beam-support-positions: with a_j = 0.2, 0.4, 0.6, 0.8 L mode 5 has nodes at every support,
  // so A + sum u0_j B_j is never Hurwitz.
  const auto b = adastab::test::semi_active_beam(5, {0.2, 0.4, 0.6, 0.8});
  try {
    Ctrl c(b.A, b.B, b.Bz, b.umin, b.umax, Vec::Ones(4));
    ADD_FAILURE() << "no throw";
  } catch (const adastab::NotWellPosedError& e) {
    EXPECT_EQ(e.argument(), "u0") << e.what();
  }
  PassiveOptions<double> o;
  o.require_stable = false;
  EXPECT_NO_THROW(Ctrl(b.A, b.B, b.Bz, b.umin, b.umax, Vec::Ones(4), o));
  // Negative damping.
  const Mat A = (Mat(2, 2) << 0, 1, -1, -0.5).finished();
  const std::vector<Mat> B{(Mat(2, 2) << 0, 0, 0, -1).finished()};
  EXPECT_THROW(Ctrl(A, B, Mat::Zero(2, 1), Vec::Constant(1, -1), Vec::Constant(1, 1), Vec::Constant(1, -0.6)),
               adastab::NotWellPosedError);
  EXPECT_NO_THROW(Ctrl(A, B, Mat::Zero(2, 1), Vec::Constant(1, -1), Vec::Constant(1, 1), Vec::Constant(1, -0.4)));
}

TEST(Passive, Preconditions) {
  const auto b = adastab::test::semi_active_beam(3, {0.3, 0.7});
  auto expect_arg = [&](const Mat& A, const std::vector<Mat>& B, const Mat& Bz, const Vec& lo, const Vec& hi,
                        const Vec& u0, const PassiveOptions<double>& o, const char* arg) {
    try {
      Ctrl c(A, B, Bz, lo, hi, u0, o);
      ADD_FAILURE() << "no throw for " << arg;
    } catch (const adastab::InvalidArgument& e) {
      EXPECT_EQ(e.argument(), arg) << e.what();
    }
  };
  const PassiveOptions<double> o0;
  const Vec u0 = Vec::Zero(2);
  expect_arg(b.A, b.B, b.Bz, b.umin, b.umax, Vec::Constant(2, 1.5), o0, "u0");
  expect_arg(b.A, b.B, b.Bz, b.umin, b.umax, Vec::Zero(3), o0, "u0");
  expect_arg(b.A, b.B, b.Bz, b.umin, b.umax, Vec::Constant(2, NAN), o0, "u0");
  expect_arg(Mat::Ones(6, 5), b.B, b.Bz, b.umin, b.umax, u0, o0, "A");
  Mat An = b.A;
  An(1, 1) = INFINITY;
  expect_arg(An, b.B, b.Bz, b.umin, b.umax, u0, o0, "A");
  expect_arg(b.A, {}, b.Bz, Vec(), Vec(), Vec(), o0, "B");
  expect_arg(b.A, {b.B[0], Mat::Zero(6, 5)}, b.Bz, b.umin, b.umax, u0, o0, "B[1]");
  std::vector<Mat> Bn = b.B;
  Bn[0](5, 5) = NAN;
  expect_arg(b.A, Bn, b.Bz, b.umin, b.umax, u0, o0, "B[0]");
  expect_arg(b.A, b.B, Mat::Zero(5, 3), b.umin, b.umax, u0, o0, "B_z");
  expect_arg(b.A, b.B, b.Bz, Vec::Zero(3), b.umax, u0, o0, "u_min");
  expect_arg(b.A, b.B, b.Bz, b.umin, Vec::Constant(2, NAN), u0, o0, "u_max");
  expect_arg(b.A, b.B, b.Bz, b.umin, b.umin, u0, o0, "u_max");
  PassiveOptions<double> o;
  o.parameter_size = -1;
  expect_arg(b.A, b.B, b.Bz, b.umin, b.umax, u0, o, "options.parameter_size");
  o = o0;
  o.disturbance_size = -2;
  expect_arg(b.A, b.B, b.Bz, b.umin, b.umax, u0, o, "options.disturbance_size");
}

TEST(Passive, AcceptsTheInputsOfTheControllerItReplacesAndNeverNaN) {
  const auto b = adastab::test::semi_active_beam(3, {0.3, 0.7});
  PassiveOptions<double> o;
  o.parameter_size = 2;  // the moving load's (p, v) as fed to LyapunovSwitching
  Ctrl c(b.A, b.B, b.Bz, b.umin, b.umax, Vec::Ones(2), o);
  const Vec x = Vec::Zero(6), g = (Vec(2) << 10.0, 13.0).finished();
  EXPECT_EQ(c.update(Ctrl::Input(0, x, Ctrl::Input::empty(), g)), Vec::Ones(2));
  EXPECT_THROW(c.update(Ctrl::Input(0, x)), adastab::DimensionError);
  const Vec gn = (Vec(2) << NAN, 13.0).finished();
  EXPECT_EQ(c.update(Ctrl::Input(0, x, Ctrl::Input::empty(), gn)), Vec::Ones(2));  // held last control
  EXPECT_TRUE(c.diagnostics().fallback_active);
  c.reset();
  EXPECT_EQ(c.diagnostics().updates, 0);
  EXPECT_STREQ(c.diagnostics().phase, "passive");
}

TEST(Passive, UpdateDoesNotAllocate) {
  const auto b = adastab::test::semi_active_beam(5, kPositions);
  Ctrl c(b.A, b.B, b.Bz, b.umin, b.umax, Vec::Ones(4));
  const Vec x = Vec::Ones(10);
  c.update(Ctrl::Input(0, x));
  adastab::test::AllocationScope scope;
  for (int k = 0; k < 10; ++k) c.update(Ctrl::Input(k, x));
  EXPECT_EQ(scope.allocations(), 0);
}

}  // namespace
