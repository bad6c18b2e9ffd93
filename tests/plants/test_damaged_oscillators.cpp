// The damaged oscillators (thesis Sec. 5.4): A before/after against the
// spring-mass equations written out by hand, K0's sign conversion, stability
// claims of the thesis (K0 stabilises both plants, the LQR of k3 = 30
// destabilises the damaged one), the exact fixed-gain cost against the
// Lyapunov identity J = x0'X x0 - x(T)'X x(T), and the precondition errors.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <unsupported/Eigen/MatrixFunctions>

#include "adastab/plants/damaged_oscillators.hpp"

namespace {

using adastab::InvalidArgument;
using adastab::plants::DamagedOscillators;
using adastab::plants::OscillatorParameters;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

double spectral_abscissa(const Mat& A) { return Eigen::EigenSolver<Mat>(A, false).eigenvalues().real().maxCoeff(); }

// Newton's law for the two masses, term by term (Fig. 5.48): k1 ties m1 to
// the base, k2 joins the masses, k3 ties m2 to the base, u pushes m2.
Vec newton_rhs(const OscillatorParameters<double>& p, double k3, const Vec& x, double u) {
  const double q1 = x(0), q2 = x(1);
  Vec dx(4);
  dx(0) = x(2);
  dx(1) = x(3);
  dx(2) = (-p.k1 * q1 - p.k2 * (q1 - q2)) / p.m1;
  dx(3) = (-k3 * q2 - p.k2 * (q2 - q1) + u) / p.m2;
  return dx;
}

// X with A'X + XA = -W by the Kronecker product (no library solver).
Mat kron_lyapunov(const Mat& A, const Mat& W) {
  const int n = static_cast<int>(A.rows());
  Mat Kr = Mat::Zero(n * n, n * n);
  const Mat I = Mat::Identity(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Kr.block(i * n, j * n, n, n) += A(j, i) * I;  // (I kron A' + A' kron I) vec(X)
      Kr.block(i * n, j * n, n, n) += (i == j ? 1.0 : 0.0) * A.transpose();
    }
  const Mat w = -W;
  const Vec x = Kr.fullPivLu().solve(Eigen::Map<const Vec>(w.data(), n * n));
  return Eigen::Map<const Mat>(x.data(), n, n);
}

template <typename F>
void expect_invalid(const char* field, F&& f) {
  try {
    f();
    ADD_FAILURE() << "expected InvalidArgument naming " << field;
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), field) << e.what();
  }
}

TEST(DamagedOscillators, DefaultsAreTable515) {
  const DamagedOscillators<double> plant;
  const auto& p = plant.parameters();
  EXPECT_EQ(p.m1, 1.0);
  EXPECT_EQ(p.m2, 1.0);
  EXPECT_EQ(p.k1, 1.0);
  EXPECT_EQ(p.k2, 1.0);
  EXPECT_EQ(p.k3, 30.0);
  EXPECT_EQ(p.k3_damaged, 0.3);
  EXPECT_EQ(plant.Ts(), 30.0);
  EXPECT_EQ(plant.T_end(), 60.0);
  EXPECT_TRUE(p.reset_state_at_damage);
  EXPECT_EQ(plant.x0(), (Vec(4) << 0.05, 0, 0, 0).finished());
  EXPECT_EQ(plant.Q(), Mat::Identity(4, 4));
  EXPECT_EQ(plant.R()(0, 0), 1.0);
  EXPECT_EQ(plant.stiffness_at(29.999), 30.0);
  EXPECT_EQ(plant.stiffness_at(30.0), 0.3);
}

TEST(DamagedOscillators, StateMatricesAgainstHandBuiltOnes) {
  const DamagedOscillators<double> plant;
  Mat before(4, 4), after(4, 4);
  before << 0, 0, 1, 0,  //
      0, 0, 0, 1,        //
      -2, 1, 0, 0,       //
      1, -31, 0, 0;
  after << 0, 0, 1, 0,  //
      0, 0, 0, 1,       //
      -2, 1, 0, 0,      //
      1, -1.3, 0, 0;
  EXPECT_LT((plant.A_before() - before).norm(), 1e-15);
  EXPECT_LT((plant.A_after() - after).norm(), 1e-15);
  EXPECT_EQ(plant.A_at(10.0), plant.A_before());
  EXPECT_EQ(plant.A_at(45.0), plant.A_after());
  EXPECT_EQ(plant.B(), (Mat(4, 1) << 0, 0, 0, 1).finished());

  // Unequal masses and springs: every parameter in its place.
  OscillatorParameters<double> p;
  p.m1 = 2.0;
  p.m2 = 0.5;
  p.k1 = 3.0;
  p.k2 = 7.0;
  p.k3 = 11.0;
  p.k3_damaged = 0.1;
  const DamagedOscillators<double> q(p);
  const Vec x = (Vec(4) << 0.3, -0.2, 0.7, 0.4).finished();
  for (double k3 : {p.k3, p.k3_damaged}) {
    const double u = 1.7;
    const Vec mine = q.A(k3) * x + q.B() * u;
    const Vec ref = newton_rhs(p, k3, x, u);
    EXPECT_LT((mine - ref).norm(), 1e-14 * ref.norm());
  }
  EXPECT_EQ(q.mass_matrix(), (Mat(2, 2) << 2.0, 0, 0, 0.5).finished());
  EXPECT_EQ(q.stiffness_matrix(11.0), (Mat(2, 2) << 10, -7, -7, 18).finished());
}

TEST(DamagedOscillators, InitialLawSignConvention) {
  const Mat Kt = DamagedOscillators<double>::K0_thesis();
  const Mat K0 = DamagedOscillators<double>::K0();
  EXPECT_EQ(Kt, (Mat(1, 4) << 0, 0, 0, -4).finished());
  EXPECT_EQ(K0, (Mat(1, 4) << 0, 0, 0, 4).finished());
  const Vec x = (Vec(4) << 0.1, 0.2, 0.3, 0.4).finished();
  EXPECT_DOUBLE_EQ((Kt * x)(0), (-K0 * x)(0));  // thesis u = K x, library u = -K x
  EXPECT_DOUBLE_EQ((-K0 * x)(0), -1.6);          // a damper on m2: force opposes q2'
}

// Sec. 5.4: K0 makes the plant asymptotically stable for any k > 0 (Theorem
// 3.1); the LQR designed for k3 = 30 destabilises the damaged plant.
TEST(DamagedOscillators, StabilityClaimsOfTheThesis) {
  const DamagedOscillators<double> plant;
  const Mat B = plant.B(), K0 = plant.K0();
  EXPECT_NEAR(spectral_abscissa(plant.A_before()), 0.0, 1e-12);  // undamped open loop
  const double sa0_before = spectral_abscissa(plant.A_before() - B * K0);
  const double sa0_after = spectral_abscissa(plant.A_after() - B * K0);
  EXPECT_LT(sa0_before, 0.0);
  EXPECT_LT(sa0_after, 0.0);
  const Mat K30 = plant.lqr_gain(30.0), K03 = plant.lqr_gain(0.3);
  const double sa_lqr_before = spectral_abscissa(plant.A_before() - B * K30);
  const double sa_lqr_after = spectral_abscissa(plant.A_after() - B * K30);
  const double sa_damaged_lqr = spectral_abscissa(plant.A_after() - B * K03);
  EXPECT_LT(sa_lqr_before, 0.0);
  EXPECT_GT(sa_lqr_after, 0.0) << "the thesis: the LQR of k3 = 30 destabilises the damaged plant";
  EXPECT_LT(sa_damaged_lqr, 0.0);
  Eigen::EigenSolver<Mat> es(plant.A_after() - B * K30, false);
  std::printf("K_LQR(k3=30) = [%.6f %.6f %.6f %.6f], K_LQR(k3=0.3) = [%.6f %.6f %.6f %.6f]\n", K30(0), K30(1),
              K30(2), K30(3), K03(0), K03(1), K03(2), K03(3));
  std::printf("spectral abscissae: K0 before %.4f after %.4f; LQR30 before %.4f after %.4f; LQR0.3 after %.4f\n",
              sa0_before, sa0_after, sa_lqr_before, sa_lqr_after, sa_damaged_lqr);
  std::printf("eig(A_after - B K_LQR30):");
  for (int i = 0; i < 4; ++i) std::printf(" %.5f%+.5fi", es.eigenvalues()(i).real(), es.eigenvalues()(i).imag());
  std::printf("\n");
}

// The exact fixed-gain cost against d/dt (x'Xx) = -x'(Q + K'RK)x with X the
// Lyapunov solution of the closed loop (also for the unstable loop, where X
// is indefinite but unique): J(T) = x0'X x0 - x(T)'X x(T).
TEST(DamagedOscillators, FixedGainCostMatchesTheLyapunovIdentity) {
  const DamagedOscillators<double> plant;
  const Mat B = plant.B(), Q = plant.Q(), R = plant.R();
  const Vec x0 = plant.x0();
  for (const Mat& K : {plant.K0(), plant.lqr_gain(30.0), plant.lqr_gain(0.3)}) {
    for (double k3 : {30.0, 0.3}) {
      const Mat Acl = plant.A(k3) - B * K;
      const Mat X = kron_lyapunov(Acl, Q + K.transpose() * R * K);
      const Vec xT = (Acl * 30.0).exp() * x0;
      const double ref = x0.dot(X * x0) - xT.dot(X * xT);
      const double J = plant.feedback_cost(k3, K, 30.0, x0);
      EXPECT_NEAR(J, ref, 1e-9 * std::max(std::abs(ref), xT.dot(xT) * X.norm())) << "k3 = " << k3;
    }
  }
  const auto lqr = plant.fixed_gain_costs(plant.lqr_gain(30.0));
  const auto k0 = plant.fixed_gain_costs(plant.K0());
  const auto damaged_lqr = plant.fixed_gain_costs(plant.lqr_gain(0.3));
  const auto thesis = adastab::plants::oscillator_thesis_results();
  std::printf("continuous fixed-gain costs J_before / J_after: LQR(k3=30) %.6f / %.6f (thesis J_after %.4f); "
              "K0 %.6f / %.6f; LQR(k3=0.3) %.6f / %.6f\n",
              lqr.before, lqr.after, thesis.J_after_lqr, k0.before, k0.after, damaged_lqr.before,
              damaged_lqr.after);
  // The thesis' LQR figure, from the plant alone (continuous LQR, exact integral).
  EXPECT_NEAR(lqr.after, thesis.J_after_lqr, 2e-3 * thesis.J_after_lqr);
  // Over the infinite horizon the CARE law of each plant beats K0 (x0'P x0 is
  // the optimum). On the truncated 30 s phase it need not: K0 barely decays
  // before Ts (abscissa -0.0023), so much of its cost lies beyond Ts.
  for (double k3 : {30.0, 0.3}) {
    const Mat Pk = adastab::linalg::solve_care(plant.A(k3), B, Q, R).P;
    const Mat Acl0 = plant.A(k3) - B * plant.K0();
    const Mat X0 = kron_lyapunov(Acl0, Q + plant.K0().transpose() * R * plant.K0());
    std::printf("k3 = %4.1f: infinite-horizon cost LQR %.6f, K0 %.6f\n", k3, x0.dot(Pk * x0), x0.dot(X0 * x0));
    EXPECT_LT(x0.dot(Pk * x0), x0.dot(X0 * x0));
  }
  EXPECT_LT(damaged_lqr.after, k0.after);
  EXPECT_LT(damaged_lqr.after, lqr.after);
  EXPECT_EQ(plant.feedback_cost(30.0, plant.K0(), 0.0, x0), 0.0);
}

TEST(DamagedOscillators, PolicyIterationSettings) {
  const auto o = DamagedOscillators<double>::policy_iteration_options();
  EXPECT_DOUBLE_EQ(o.measurement_spacing, 0.165);
  EXPECT_EQ(o.measurements, 10);
  EXPECT_DOUBLE_EQ(DamagedOscillators<double>::adaptation_period(), 1.65);
  EXPECT_LT(o.eps_stop, o.eps_start);
  EXPECT_EQ(o.restart, adastab::PolicyRestart::InitialPolicy);
  // The settings construct the controller (its own validation) with this plant's B, Q, R, K0.
  const DamagedOscillators<double> plant;
  adastab::PolicyIteration<double> pi(plant.B(), plant.Q(), plant.R(), plant.K0(), o);
  EXPECT_EQ(pi.gain(), plant.K0());
  const auto t = adastab::plants::oscillator_thesis_results();
  EXPECT_NEAR(100.0 * (1.0 - t.J_after_adaptive / t.J_after_lqr), t.improvement_percent, 5e-3);
}

TEST(DamagedOscillators, BadParametersNameTheField) {
  auto with = [](auto change) {
    OscillatorParameters<double> p;
    change(p);
    return [p] { DamagedOscillators<double> d(p); };
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_invalid("OscillatorParameters::m1", with([](auto& p) { p.m1 = 0; }));
  expect_invalid("OscillatorParameters::m2", with([nan](auto& p) { p.m2 = nan; }));
  expect_invalid("OscillatorParameters::k1", with([](auto& p) { p.k1 = -1; }));
  expect_invalid("OscillatorParameters::k2", with([](auto& p) { p.k2 = 0; }));
  expect_invalid("OscillatorParameters::k3", with([](auto& p) { p.k3 = 0; }));
  expect_invalid("OscillatorParameters::k3_damaged", with([](auto& p) { p.k3_damaged = -0.3; }));
  expect_invalid("OscillatorParameters::Ts", with([](auto& p) { p.Ts = 0; }));
  expect_invalid("OscillatorParameters::T_end", with([](auto& p) { p.T_end = p.Ts; }));
  expect_invalid("OscillatorParameters::x0", with([nan](auto& p) { p.x0(1) = nan; }));
  expect_invalid("OscillatorParameters::Q", with([](auto& p) { p.Q(0, 0) = 0; }));
  expect_invalid("OscillatorParameters::R", with([](auto& p) { p.R = 0; }));
  EXPECT_THROW(with([](auto& p) { p.x0 = Vec::Zero(3); })(), adastab::DimensionError);
  EXPECT_THROW(with([](auto& p) { p.Q = Mat::Identity(3, 3); })(), adastab::DimensionError);
  const DamagedOscillators<double> plant;
  expect_invalid("k3", [&] { plant.A(-1.0); });
  expect_invalid("duration", [&] { plant.feedback_cost(30.0, plant.K0(), -1.0, plant.x0()); });
  EXPECT_THROW(plant.feedback_cost(30.0, Mat::Zero(1, 3), 1.0, plant.x0()), adastab::DimensionError);
}

}  // namespace
