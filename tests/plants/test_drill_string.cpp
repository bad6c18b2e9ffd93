// Drill-string plant (thesis Sec. 5.1): friction (5.1) piecewise, the linear
// part (5.2)-(5.8) against independently built matrices and eigenproblems,
// the reference motion (5.13)-(5.14) with docs/interpretations.md#lqg-and-drill-string-misprints, the error
// coordinates (5.16), the open-loop stick-slip limit cycle, the noise, the
// spectral-sweep helpers, and every precondition's error.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <string>
#include <vector>

#include "adastab/plants/drill_string.hpp"

namespace {

using namespace adastab::plants;
using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;

// One classical RK4 step of x' = f(t, x), buffers supplied by the caller.
struct Rk4 {
  Vec k1, k2, k3, k4, tmp;
  explicit Rk4(Eigen::Index n) : k1(n), k2(n), k3(n), k4(n), tmp(n) {}
  template <typename F>
  void step(F&& f, double t, double h, Vec& x) {
    f(t, x, k1);
    tmp = x + 0.5 * h * k1;
    f(t + 0.5 * h, tmp, k2);
    tmp = x + 0.5 * h * k2;
    f(t + 0.5 * h, tmp, k3);
    tmp = x + h * k3;
    f(t + h, tmp, k4);
    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
};

// ---- Friction, Eq. (5.1) ---------------------------------------------------

TEST(DrillStringFriction, SlipBranchMatchesFormula) {
  const auto p = table_5_3_first_stage();
  // Hand-evaluated (5.1): (T_C + (T_B - T_C) e^{-c_v |w|}) sign(w) + f_T w.
  EXPECT_NEAR(friction_torque(p, 10.0), 200.0 + 10.0 * std::exp(-0.5) + 0.01, 1e-12);
  EXPECT_NEAR(friction_torque(p, -10.0), -(200.0 + 10.0 * std::exp(-0.5)) - 0.01, 1e-12);
  EXPECT_NEAR(friction_torque(p, 100.0), 200.0 + 10.0 * std::exp(-5.0) + 0.1, 1e-12);
  EXPECT_NEAR(friction_torque(p, 1e-3), 200.0 + 10.0 * std::exp(-5e-5) + 1e-6, 1e-12);
  const auto q = table_5_3_second_stage();
  EXPECT_NEAR(friction_torque(q, 2.0), 45.0 + 265.5518 * std::exp(-0.1) + 0.002, 1e-11);
  EXPECT_EQ(friction_branch(p, 10.0), FrictionBranch::Slip);
  EXPECT_EQ(friction_branch(p, p.omega_c), FrictionBranch::Slip);  // ">=" in (5.1)
  EXPECT_EQ(friction_branch(p, -p.omega_c), FrictionBranch::Slip);
}

TEST(DrillStringFriction, StickBranchIsTheRampOfEq51) {
  const auto p = table_5_3_first_stage();
  const double top = 200.0 + 10.0 * std::exp(-0.05 * 1e-4) + 0.001 * 1e-4;  // T at w_c
  EXPECT_EQ(friction_torque(p, 0.0), 0.0);
  EXPECT_NEAR(friction_torque(p, 0.5e-4), 0.5 * top, 1e-10);
  EXPECT_NEAR(friction_torque(p, -0.25e-4), -0.25 * top, 1e-10);
  EXPECT_EQ(friction_branch(p, 0.99e-4), FrictionBranch::Stick);
  EXPECT_EQ(friction_branch(p, 0.0), FrictionBranch::Stick);
  EXPECT_NEAR(friction_torque_slope(p, 0.3e-4), top / 1e-4, 1e-6 * top / 1e-4);
}

TEST(DrillStringFriction, ContinuousAtTheBandEdgesWithASlopeJump) {
  for (const auto& p : {table_5_3_first_stage(), table_5_3_second_stage(), table_5_4_T1(), table_5_4_T2()}) {
    const double wc = p.omega_c;
    for (double s : {1.0, -1.0}) {
      const double inside = friction_torque(p, s * wc * (1 - 1e-12));
      const double edge = friction_torque(p, s * wc);
      const double outside = friction_torque(p, s * wc * (1 + 1e-12));
      EXPECT_NEAR(inside, edge, 1e-8 * std::abs(edge));
      EXPECT_NEAR(outside, edge, 1e-8 * std::abs(edge));
      // Slope: ~T_B / w_c inside, the Stribeck slope outside.
      const double in = friction_torque_slope(p, s * wc * 0.5);
      const double out = friction_torque_slope(p, s * wc * 2);
      EXPECT_GT(in, 1e5);
      EXPECT_NEAR(out, -p.c_v * (p.T_B - p.T_C) * std::exp(-p.c_v * 2 * wc) + p.f_T, 1e-12);
    }
    // Odd function.
    for (double w : {3e-5, 2e-4, 0.7, 10.0, 40.0}) EXPECT_DOUBLE_EQ(friction_torque(p, -w), -friction_torque(p, w));
  }
}

TEST(DrillStringFriction, SlopeMatchesCentralDifferencesInsideEachBranch) {
  const auto p = table_5_3_second_stage();
  for (double w : {-12.0, -0.3, 2e-3, 0.5, 10.0, 25.0}) {
    const double d = 1e-6 * std::max(1.0, std::abs(w)) * 1e-2;
    const double fd = (friction_torque(p, w + d) - friction_torque(p, w - d)) / (2 * d);
    EXPECT_NEAR(friction_torque_slope(p, w), fd, 1e-5 * std::max(1.0, std::abs(fd))) << "w = " << w;
  }
  for (double w : {-5e-5, 0.0, 7e-5}) {
    const double d = 1e-7;
    const double fd = (friction_torque(p, w + d) - friction_torque(p, w - d)) / (2 * d);
    EXPECT_NEAR(friction_torque_slope(p, w), fd, 1e-6 * fd);
  }
}

TEST(DrillStringFriction, ParameterSetsAreTheThesisTables) {
  const auto a = table_5_3_first_stage(), b = table_5_3_second_stage();
  EXPECT_EQ(a.T_C, 200.0);
  EXPECT_EQ(a.T_B, 210.0);
  EXPECT_EQ(b.T_C, 45.0);
  EXPECT_EQ(b.T_B, 310.5518);
  for (const auto& p : {a, b, table_5_4_T1(), table_5_4_T2()}) {
    EXPECT_EQ(p.c_v, 0.05);
    EXPECT_EQ(p.f_T, 0.001);
    EXPECT_EQ(p.omega_c, 1e-4);
  }
  EXPECT_EQ(table_5_4_T1().T_C, 60.0);
  EXPECT_EQ(table_5_4_T1().T_B, 200.0);
  EXPECT_EQ(table_5_4_T2().T_C, 100.0);
  EXPECT_EQ(table_5_4_T2().T_B, 160.0);
  // Table 5.3: "chosen to provide an unchanged friction torque value for w_d".
  EXPECT_NEAR(friction_torque(a, 10.0), friction_torque(b, 10.0), 1e-5);
  // docs/interpretations.md#missing-table-5-2.
  EXPECT_EQ(single_friction_parameters().T_B, a.T_B);
}

// ---- Linear part, Eqs. (5.2)-(5.8) -----------------------------------------

// The test's own assembly of the chain (springs between consecutive bodies).
struct Chain {
  Mat M, K, C;
};
Chain chain(const DrillStringParameters<>& p) {
  Chain c{Mat::Zero(4, 4), Mat::Zero(4, 4), Mat::Zero(4, 4)};
  for (int i = 0; i < 4; ++i) c.M(i, i) = p.I[i];
  for (int i = 0; i < 3; ++i) {
    Eigen::Matrix2d e;
    e << 1, -1, -1, 1;
    c.K.block(i, i, 2, 2) += p.k[i] * e;
    c.C.block(i, i, 2, 2) += p.c[i] * e;
  }
  return c;
}

DrillStringParameters<> distinct_parameters() {
  DrillStringParameters<> p;
  p.k = {150.0, 200.0, 320.0};  // distinct: the xi3 typo of Eq. (5.14) shows
  p.c = {0.8, 1.0, 1.3};
  return p;
}

std::vector<double> sorted(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v;
}

TEST(DrillStringLinear, UndampedFrequenciesMatchTheGeneralisedEigenproblem) {
  auto p = distinct_parameters();
  p.c = {0.0, 0.0, 0.0};
  const Chain ch = chain(p);
  Eigen::GeneralizedSelfAdjointEigenSolver<Mat> ges(ch.K, ch.M);
  std::vector<double> omega;
  for (int i = 0; i < 4; ++i) omega.push_back(std::sqrt(std::max(0.0, ges.eigenvalues()(i))));
  // The mechanical block of the header's A (rows/cols 0..7) with c = 0.
  const Mat A = drill_string_A(p).topLeftCorner(8, 8);
  Eigen::EigenSolver<Mat> es(A);
  std::vector<double> im;
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(es.eigenvalues()(i).real(), 0.0, 1e-8);
    if (es.eigenvalues()(i).imag() >= -1e-9) im.push_back(std::abs(es.eigenvalues()(i).imag()));
  }
  ASSERT_GE(im.size(), 4u);
  im = sorted(im);
  im.erase(im.begin(), im.end() - 4);  // the double zero of the free rotation appears twice
  omega = sorted(omega);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(im[i], omega[i], 1e-8 * omega.back()) << i;
  EXPECT_NEAR(omega[0], 0.0, 1e-6);  // free rotation
  EXPECT_GT(omega[1], 1.0);
}

TEST(DrillStringLinear, DampedEigenvaluesMatchAQuadraticEigenproblem) {
  const auto p = distinct_parameters();
  const Chain ch = chain(p);
  // Second companion linearisation, built here: L(l) = l [[M,0],[0,I]] - [[-C,-K],[I,0]].
  Mat Aq = Mat::Zero(8, 8), Bq = Mat::Identity(8, 8);
  Aq.topLeftCorner(4, 4) = -ch.C;
  Aq.topRightCorner(4, 4) = -ch.K;
  Aq.bottomLeftCorner(4, 4).setIdentity();
  Bq.topLeftCorner(4, 4) = ch.M;
  Eigen::GeneralizedEigenSolver<Mat> ges(Aq, Bq);
  Eigen::EigenSolver<Mat> es(drill_string_A(p).topLeftCorner(8, 8));
  // Every header eigenvalue is a root of det(l^2 M + l C + K) found by the
  // generalized solver (matched by nearest distance).
  const Eigen::VectorXcd ref = ges.eigenvalues();
  for (int i = 0; i < 8; ++i) {
    double best = 1e300;
    for (int j = 0; j < 8; ++j) best = std::min(best, std::abs(es.eigenvalues()(i) - ref(j)));
    // The double zero of the free rotation is defective (a Jordan block):
    // its computed value is only sqrt(eps ||A||) ~ 1e-6 accurate.
    const double mag = std::abs(es.eigenvalues()(i));
    const double tol = mag < 1e-4 ? 1e-5 : 1e-7 * (1 + mag);
    EXPECT_LT(best, tol) << es.eigenvalues()(i);
  }
}

TEST(DrillStringLinear, MotorCoupledEigenvaluesSolveTheCharacteristicEquation) {
  // With u = 0, Eq. (5.3) gives T_D = -(K_e^2/L) l phi0 / (l + R/L), so each
  // eigenvalue l of the 9x9 A makes (l + R/L)(l^2 M + l C + K) + (K_e^2/L) l e0 e0'
  // singular.
  const auto p = distinct_parameters();
  const Chain ch = chain(p);
  const Mat A = drill_string_A(p);
  Eigen::EigenSolver<Mat> es(A);
  for (int i = 0; i < 9; ++i) {
    const std::complex<double> l = es.eigenvalues()(i);
    Eigen::MatrixXcd P = (l + p.R_dc / p.L) * (l * l * ch.M + l * ch.C + ch.K).cast<std::complex<double>>();
    P(0, 0) += p.K_e * p.K_e / p.L * l;
    Eigen::JacobiSVD<Eigen::MatrixXcd> svd(P);
    const double smin = svd.singularValues()(3), smax = svd.singularValues()(0);
    EXPECT_LT(smin, 1e-9 * smax) << "eigenvalue " << l;
  }
  // B, Bz of Eqs. (5.7), (5.8), (5.31).
  const Vec B = drill_string_B(p);
  EXPECT_EQ(B(8), p.K_e / p.L);
  EXPECT_EQ(B.head(8).norm(), 0.0);
  const Mat Bz = drill_string_Bz(p, {2, 3});
  EXPECT_EQ(Bz(6, 0), -1.0 / p.I[2]);
  EXPECT_EQ(Bz(7, 1), -1.0 / p.I[3]);
  EXPECT_EQ(Bz.cwiseAbs().sum(), 1.0 / p.I[2] + 1.0 / p.I[3]);
}

// ---- Reference motion, Eqs. (5.12)-(5.14), (5.32) ----------------------------

TEST(DrillStringReference, StaticTwistIsEq514WithNote13) {
  const auto p = distinct_parameters();
  const double k1 = p.k[0], k2 = p.k[1], k3 = p.k[2], T = 123.0;
  const auto xi = drill_string_static_twist(p, {3}, std::vector<double>{T});
  EXPECT_NEAR(xi[0], -T / k1, 1e-14);
  EXPECT_NEAR(xi[1], -T * (k1 + k2) / (k1 * k2), 1e-14);
  EXPECT_NEAR(xi[2], -T * (k1 * k2 + k2 * k3 + k3 * k1) / (k1 * k2 * k3), 1e-14);
  // The printed numerator k1 k2 + k2 k3 + k3 k2 differs for distinct k.
  EXPECT_GT(std::abs(xi[2] + T * (k1 * k2 + k2 * k3 + k3 * k2) / (k1 * k2 * k3)), 1e-3);
  // Eq. (5.32): T1 on body 3, T2 on body 2.
  const double T1 = 70.0, T2 = 40.0;
  const auto x2 = drill_string_static_twist(p, {2, 3}, std::vector<double>{T2, T1});
  EXPECT_NEAR(x2[0], -(T1 + T2) / k1, 1e-14);
  EXPECT_NEAR(x2[1], -(T1 + T2) * (k1 + k2) / (k1 * k2), 1e-14);
  EXPECT_NEAR(x2[2], -T1 * (k1 * k2 + k2 * k3 + k3 * k1) / (k1 * k2 * k3) - T2 * (k1 + k2) / (k1 * k2), 1e-14);
}

TEST(DrillStringReference, OperatingPointSolvesEq512) {
  const auto p = distinct_parameters();
  for (const auto& name : drill_string_scenario_names()) {
    const DrillStringPlant<> plant(p, drill_string_scenario(name));
    // Closed form (5.13): u_d = (R T + K_e^2 w_d) / K_e with T the total friction at w_d.
    double T = 0;
    for (const auto& ch : plant.scenario().channels) T += friction_torque(ch.schedule.front().params, 10.0);
    EXPECT_NEAR(plant.u_d(), (p.R_dc * T + p.K_e * p.K_e * 10.0) / p.K_e, 1e-12 * plant.u_d());
    // A x_d(t) + B u_d + Bz T_ref = x_d'(t) = [w_d 1_4; 0_5] for any t.
    for (double t : {0.0, 0.37, 5.0}) {
      const Vec r = plant.A() * plant.reference_state(t) + plant.B() * plant.u_d() +
                    plant.Bz() * plant.reference_friction() - plant.reference_rate();
      EXPECT_LT(r.norm(), 1e-10 * (plant.A().norm() * plant.reference_state(t).norm())) << name << " t=" << t;
    }
    // Nonlinear error dynamics vanish at eps = 0, u_eps = 0 (noise-free time).
    Vec e0 = Vec::Zero(9), d(9);
    if (plant.scenario().channels.front().noise_variance == 0) {
      plant.rhs(0.5, e0, 0.0, d);
      EXPECT_LT(d.norm(), 1e-9) << name;
    }
  }
}

TEST(DrillStringReference, LinearModelSettlesOnTheHandDerivedEquilibrium) {
  // Physical linear model (5.4) with the friction frozen at T = T_F(w_d) and
  // u = u_d, from rest: velocities -> w_d, twists -> xi of Eq. (5.14) (note 13),
  // T_D -> T. Integrated by RK4 (non-stiff: |eig A| < 300).
  const auto p = distinct_parameters();
  const DrillStringPlant<> plant(p, drill_string_scenario("single_friction"));
  const double T = friction_torque(single_friction_parameters(), 10.0);
  const double k1 = p.k[0], k2 = p.k[1], k3 = p.k[2];
  const Mat& A = plant.A();
  const Vec& B = plant.B();
  const Vec Bz = plant.Bz().col(0);
  const double ud = plant.u_d();
  auto f = [&](double, const Vec& x, Vec& dx) { dx.noalias() = A * x + B * ud + Bz * T; };
  Vec x = Vec::Zero(9);
  Rk4 rk(9);
  const double h = 1e-3;
  for (int i = 0; i < 40000; ++i) rk.step(f, i * h, h, x);
  for (int i = 4; i < 8; ++i) EXPECT_NEAR(x(i), 10.0, 1e-6);
  EXPECT_NEAR(x(1) - x(0), -T / k1, 1e-6);
  EXPECT_NEAR(x(2) - x(0), -T * (k1 + k2) / (k1 * k2), 1e-6);
  EXPECT_NEAR(x(3) - x(0), -T * (k1 * k2 + k2 * k3 + k3 * k1) / (k1 * k2 * k3), 1e-6);
  EXPECT_NEAR(x(8), T, 1e-6 * T);
  EXPECT_NEAR(x(8), (p.K_e * ud - p.K_e * p.K_e * x(4)) / p.R_dc, 1e-6 * T);  // (5.3) at rest
}

// ---- Error coordinates, Eq. (5.16) -------------------------------------------

TEST(DrillStringError, ErrorDynamicsAreThePhysicalOnesShifted) {
  // eps' = x'(x_d + eps, u_d + u_eps) - x_d' exactly (Eq. (5.16)).
  const DrillStringParameters<> p;
  std::srand(7);
  for (const auto& name : drill_string_scenario_names()) {
    const DrillStringPlant<> plant(p, drill_string_scenario(name));
    for (double t : {0.1, 0.99, 1.0, 1.3, 4.0}) {
      for (int rep = 0; rep < 3; ++rep) {
        Vec eps = Vec::Random(9);
        eps(7) *= 10;  // bit speed anywhere in [0, 20]
        if (rep == 2) eps(7) = -10 + 3e-5;  // bit in the stick band
        const double ue = 17.0 * rep - 20.0;
        Vec de(9), dx(9);
        plant.rhs(t, eps, ue, de);
        plant.rhs_physical(t, plant.to_physical(t, eps), plant.u_d() + ue, dx);
        const Vec diff = de - (dx - plant.reference_rate());
        EXPECT_LT(diff.norm(), 1e-9 * (1 + dx.norm())) << name << " t=" << t;
        // And = A eps + B u_eps + Bz z with z the measured disturbance.
        Vec z(plant.disturbance_size());
        plant.disturbance(t, eps, z);
        const Vec lin = plant.A() * eps + plant.B() * ue + plant.Bz() * z;
        EXPECT_LT((de - lin).norm(), 1e-9 * (1 + de.norm()));
      }
    }
  }
}

TEST(DrillStringError, InitialErrorStateIsEq518) {
  const DrillStringPlant<> plant(DrillStringParameters<>{}, drill_string_scenario("single_friction"));
  const Vec e0 = plant.initial_error_state();
  const auto xi = plant.static_twist();
  const double T = plant.reference_friction()(0);
  Vec expect(9);
  expect << 0, -xi[0], -xi[1], -xi[2], -10, -10, -10, -10, -T;
  EXPECT_LT((e0 - expect).norm(), 1e-12);
  EXPECT_NEAR(T, 206.0753066, 1e-6);
  EXPECT_NEAR(plant.u_d(), (0.472 * T + 4.9 * 4.9 * 10) / 4.9, 1e-12);
  EXPECT_NEAR(plant.u_eps_min(), -200 - plant.u_d(), 1e-12);
  EXPECT_NEAR(plant.u_eps_max(), 200 - plant.u_d(), 1e-12);
}

TEST(DrillStringError, JacobianMatchesFiniteDifferences) {
  const DrillStringPlant<> plant(DrillStringParameters<>{}, drill_string_scenario("two_frictions"));
  for (double w3 : {-9.99995, 0.5, 5.0}) {  // bit: stick band, slip, slip
    Vec eps = Vec::Random(9) * 0.1;
    eps(7) = w3;
    eps(6) = -10 + 4e-5;  // body 2 in its stick band
    Mat J(9, 9);
    plant.jacobian(0.3, eps, J);
    Vec f0(9), f1(9), f2(9);
    for (int c = 0; c < 9; ++c) {
      const double d = (c == 6 || (c == 7 && w3 < -9)) ? 1e-8 : 1e-6;
      Vec ep = eps, em = eps;
      ep(c) += d;
      em(c) -= d;
      plant.rhs(0.3, ep, 1.0, f1);
      plant.rhs(0.3, em, 1.0, f2);
      const Vec fd = (f1 - f2) / (2 * d);
      EXPECT_LT((J.col(c) - fd).norm(), 1e-5 * (1 + fd.norm())) << "column " << c << " w3 " << w3;
    }
  }
}

TEST(DrillStringError, SuppliedNoiseAndFrozenPhasesForALoop) {
  const DrillStringParameters<> p;
  const DrillStringPlant<> plant(p, drill_string_scenario("noise_200", 5));
  std::srand(11);
  const Vec eps = Vec::Random(9);
  const double t = 0.4321, ue = 3.0;
  Vec w(1), d1(9), d2(9), d3(9), z1(1), z2(1);
  plant.noise(t, w);
  EXPECT_EQ(w(0), plant.scenario().channels[0].noise_at(t));
  EXPECT_NE(w(0), 0.0);
  plant.rhs(t, eps, ue, d1);
  plant.rhs(t, eps, ue, w, d2);
  EXPECT_EQ((d1 - d2).norm(), 0.0);
  plant.rhs(t, eps, ue, Vec::Zero(1), d3);
  EXPECT_LT((d1 - d3 - plant.Bz().col(0) * w(0)).norm(), 1e-12 * d1.norm());
  plant.disturbance(t, eps, z1);
  plant.disturbance(t, eps, w, z2);
  EXPECT_EQ(z1(0), z2(0));
  // Frozen phases of the switched friction: time-invariant copies.
  const DrillStringPlant<> sw(p, drill_string_scenario("switched_friction"));
  const auto before = sw.frozen_at(0.0), after = sw.frozen_at(1.0);
  EXPECT_TRUE(before.event_times().empty());
  EXPECT_EQ(before.u_d(), sw.u_d());
  EXPECT_EQ(after.reference_friction()(0), sw.reference_friction()(0));
  sw.rhs(0.5, eps, ue, d1);
  before.rhs(1.0, eps, ue, d2);  // at the switch instant: still the first stage
  EXPECT_EQ((d1 - d2).norm(), 0.0);
  sw.rhs(5.0, eps, ue, d1);
  after.rhs(0.5, eps, ue, d2);
  EXPECT_EQ((d1 - d2).norm(), 0.0);
}

// ---- Qualitative behaviour: stick-slip without control ------------------------

TEST(DrillStringOpenLoop, LinearisedStabilityAtTheSetpoint) {
  // u_eps = 0 (constant voltage u_d): with Table 5.3's first stage the
  // Stribeck slope at w_d (-0.30 N m s/rad) is outweighed by the damping and
  // the operating point is stable; with the second stage (-8.05) a pair of
  // eigenvalues crosses into the right half-plane (the self-excited stick-slip
  // of the thesis' "u_eps = 0 ... diverges" remark).
  const DrillStringParameters<> p;
  auto max_real = [&](const FrictionParameters<>& fp) {
    DrillStringScenario<> s = drill_string_scenario("single_friction");
    s.channels[0].schedule = {{0.0, fp}};
    const DrillStringPlant<> plant(p, s);
    Mat J(9, 9);
    plant.jacobian(0.0, Vec::Zero(9), J);
    Eigen::EigenSolver<Mat> es(J);
    double m = -1e300;
    for (int i = 0; i < 9; ++i)
      if (std::abs(es.eigenvalues()(i)) > 1e-8) m = std::max(m, es.eigenvalues()(i).real());
    return m;
  };
  std::printf("max Re(eig) of the linearisation at w_d: Table 5.3 stage 1 %.4f, stage 2 %.4f, Table 5.4 T1 %.4f\n",
              max_real(table_5_3_first_stage()), max_real(table_5_3_second_stage()), max_real(table_5_4_T1()));
  EXPECT_LT(max_real(table_5_3_first_stage()), -0.1);
  EXPECT_GT(max_real(table_5_3_second_stage()), 1.0);
  EXPECT_GT(max_real(table_5_4_T1()), 0.0);
}

TEST(DrillStringOpenLoop, SecondStageFrictionGivesAStickSlipLimitCycle) {
  // Constant voltage u_d from rest with Table 5.3's second-stage friction:
  // the bit speed returns repeatedly into the stick band (|w| < w_c) and
  // overshoots far above w_d. RK4 with h = 5e-7 s: the stick band's stiff
  // eigenvalue ~ -T_B/(w_c I3) = -2.6e6 1/s gives h lambda = -1.3, inside
  // RK4's stability interval (-2.78, 0).
  const DrillStringParameters<> p;
  DrillStringScenario<> s = drill_string_scenario("single_friction");
  s.channels[0].schedule = {{0.0, table_5_3_second_stage()}};
  const DrillStringPlant<> plant(p, s);
  auto f = [&](double t, const Vec& e, Vec& de) { plant.rhs(t, e, 0.0, de); };
  Vec eps = plant.initial_error_state();
  Rk4 rk(9);
  const double h = 5e-7, T = 3.0, wc = 1e-4;
  const long n = static_cast<long>(T / h);
  int stick_entries = 0;
  bool in_stick = true, slipping_seen = false;
  double wmax_late = -1e9, wmin_late = 1e9;
  for (long i = 0; i < n; ++i) {
    rk.step(f, static_cast<double>(i) * h, h, eps);
    const double w = plant.channel_speed(0, eps);
    ASSERT_TRUE(std::isfinite(w));
    const bool st = std::abs(w) < wc;
    if (st && !in_stick && slipping_seen) ++stick_entries;
    if (!st && std::abs(w) > 1.0) slipping_seen = true;
    in_stick = st;
    if (static_cast<double>(i) * h > 1.5) {
      wmax_late = std::max(wmax_late, w);
      wmin_late = std::min(wmin_late, w);
    }
  }
  std::printf("stick-slip: %d re-sticks in %.1f s, bit speed in [%.3g, %.3g] rad/s over [1.5, 3] s\n",
              stick_entries, T, wmin_late, wmax_late);
  EXPECT_GE(stick_entries, 2);
  EXPECT_GT(wmax_late, 20.0);     // far above w_d = 10: not settling
  EXPECT_LT(wmin_late, wc);       // the bit stops again late in the run
  EXPECT_GT(wmin_late, -1e-3);    // it sticks, it does not reverse
}

// ---- Scenarios, schedule, noise ----------------------------------------------

TEST(DrillStringScenarios, NamesDurationsAndSchedules) {
  const std::vector<std::string> names{"single_friction", "noise_1", "noise_200", "switched_friction",
                                       "two_frictions"};
  EXPECT_EQ(drill_string_scenario_names(), names);
  const auto sw = drill_string_scenario("switched_friction");
  EXPECT_EQ(sw.duration, 9.0);
  ASSERT_EQ(sw.event_times().size(), 1u);
  EXPECT_EQ(sw.event_times()[0], 1.0);
  const auto& ch = sw.channels[0];
  EXPECT_EQ(ch.params_at(0.999).T_C, 200.0);
  EXPECT_EQ(ch.params_at(200 * 0.005).T_C, 45.0);  // t = 1 computed as 200 h
  EXPECT_EQ(ch.params_at(1.0 - 1e-12).T_C, 45.0);  // within the time tolerance
  EXPECT_EQ(ch.params_at(8.0).T_C, 45.0);
  EXPECT_EQ(drill_string_scenario("single_friction").duration, 8.0);
  EXPECT_EQ(drill_string_scenario("noise_200").channels[0].noise_variance, 200.0);
  EXPECT_EQ(drill_string_scenario("noise_1").channels[0].noise_variance, 1.0);
  const auto two = drill_string_scenario("two_frictions");
  ASSERT_EQ(two.channels.size(), 2u);
  EXPECT_EQ(two.channels[0].body, 2);  // z = [T2, T1], Eq. (5.30)
  EXPECT_EQ(two.channels[1].body, 3);
  const DrillStringPlant<> plant(DrillStringParameters<>{}, two);
  EXPECT_EQ(plant.disturbance_size(), 2);
  EXPECT_NEAR(plant.reference_friction().sum(), friction_torque(table_5_4_T1(), 10.0) +
                                                   friction_torque(table_5_4_T2(), 10.0), 1e-12);
}

TEST(DrillStringScenarios, NoiseIsUniformWithTheStatedVariance) {
  const auto s = drill_string_scenario("noise_200", 42);
  const auto& ch = s.channels[0];
  const int N = 40000;
  double sum = 0, sq = 0, amax = 0;
  for (int k = 0; k < N; ++k) {
    const double v = ch.noise_at(k * 0.005);
    EXPECT_EQ(v, ch.noise_at(k * 0.005 + 0.0025));  // held over a period
    sum += v;
    sq += v * v;
    amax = std::max(amax, std::abs(v));
  }
  const double mean = sum / N, var = sq / N - mean * mean;
  std::printf("noise_200: mean %.4f, variance %.2f (200), max |v| %.3f (bound %.3f)\n", mean, var, amax,
              std::sqrt(600.0));
  EXPECT_NEAR(mean, 0.0, 4 * std::sqrt(200.0 / N));
  EXPECT_NEAR(var, 200.0, 0.03 * 200.0);          // sd of the estimate ~0.45 %
  EXPECT_LE(amax, std::sqrt(3 * 200.0));
  EXPECT_GT(amax, 0.99 * std::sqrt(3 * 200.0));   // uniform: reaches the bound
  // Deterministic per seed; different seeds differ.
  const auto s2 = drill_string_scenario("noise_200", 43);
  EXPECT_EQ(ch.noise_at(1.234), drill_string_scenario("noise_200", 42).channels[0].noise_at(1.234));
  EXPECT_NE(ch.noise_at(1.234), s2.channels[0].noise_at(1.234));
  EXPECT_EQ(drill_string_scenario("single_friction").channels[0].noise_at(3.0), 0.0);
}

// ---- Design, metrics, thesis figures -------------------------------------------

TEST(DrillStringDesignAndMetrics, ThesisValues) {
  const auto d = thesis_design();
  EXPECT_EQ(d.Q.rows(), 9);
  EXPECT_EQ(d.Q.trace(), 8.0);
  EXPECT_EQ(d.Q(8, 8), 0.0);
  EXPECT_EQ(d.R(0, 0), 1e-4);
  EXPECT_EQ(d.V(3, 3), 5.5);
  EXPECT_EQ(d.W(0, 0), 1.0);
  EXPECT_EQ(d.h, 0.005);
  EXPECT_EQ(d.n_max, 3);
  EXPECT_EQ(d.S, 220);
  EXPECT_EQ(d.S_min, 40);
  EXPECT_EQ(d.i_T, 300);
  EXPECT_EQ(thesis_design(2).W.rows(), 2);
  const DrillStringPlant<> plant(DrillStringParameters<>{}, drill_string_scenario("single_friction"));
  const auto w = plant.metric_weights();
  Vec e = Vec::Ones(9);
  EXPECT_EQ(w.J_x_rate(e), 8.0);
  // E_u over 8 s at the operating voltage: the bulk of the thesis' ~83-88 kJ.
  const double Eu8 = 8 * w.E_u_rate(0.0);
  std::printf("u_d = %.4f V, E_u(u = u_d, 8 s) = %.0f J\n", plant.u_d(), Eu8);
  EXPECT_NEAR(Eu8, 8 * plant.u_d() * plant.u_d() / 0.472, 1e-9 * Eu8);
  EXPECT_GT(Eu8, 0.9 * 83000);
  EXPECT_LT(Eu8, 83000);
}

TEST(DrillStringDesignAndMetrics, ThesisFigureTable) {
  const auto* f = find_drill_string_thesis_figure("single_friction", "ar_lqr_finite", "J_x");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->value, 91.73);
  EXPECT_EQ(find_drill_string_thesis_figure("switched_friction", "lqg", "J_x")->value, 90.28);
  EXPECT_EQ(find_drill_string_thesis_figure("two_frictions", "ar_lqr_finite", "J_x")->value, 96.04);
  EXPECT_EQ(find_drill_string_thesis_figure("single_friction", "ar_lqr_infinite", "J_x"), nullptr);
  const auto names = drill_string_scenario_names();
  for (const auto& g : kDrillStringThesisFigures) {
    const bool known = std::string(g.scenario) == "all" ||
                       std::find(names.begin(), names.end(), g.scenario) != names.end();
    EXPECT_TRUE(known) << g.scenario;
    EXPECT_TRUE(std::string(g.controller) == "ar_lqr_finite" || std::string(g.controller) == "lqg");
    EXPECT_GT(g.value, 0.0);
  }
}

// ---- Spectral sweep -------------------------------------------------------------

TEST(DrillStringSweep, GridAndWindows) {
  SpectralSweep<> sw;
  const auto f = sw.frequencies();
  ASSERT_EQ(f.size(), 30u);
  EXPECT_DOUBLE_EQ(f.front(), 0.1);
  EXPECT_DOUBLE_EQ(f.back(), 20.0);
  for (std::size_t i = 1; i < f.size(); ++i) EXPECT_NEAR(f[i] / f[i - 1], std::pow(200.0, 1.0 / 29), 1e-12);
  for (double fr : f) {
    const double periods = sw.measure_time(fr) * fr;
    EXPECT_NEAR(periods, std::round(periods), 1e-9);
    EXPECT_GE(sw.measure_time(fr), 2.0 - 1e-12);
    EXPECT_GE(sw.settle_time(fr), 5.0);
  }
  EXPECT_NEAR(sw.duration(0.1), 30.0 + 40.0, 1e-9);
  EXPECT_NEAR(sw.disturbance(0.25, 1.0), 1.0, 1e-12);
}

TEST(DrillStringSweep, AmplitudeEstimatorOnASyntheticSignal) {
  const double f = 1.7;
  const int n = 4000;
  Vec t(n), y(n);
  for (int i = 0; i < n; ++i) {
    t(i) = i * 0.005;
    y(i) = 3.0 + 0.8 * std::sin(2 * M_PI * f * t(i) + 0.6) + 50 * std::exp(-3 * t(i));
  }
  EXPECT_NEAR(steady_state_amplitude<double>(t, y, f, 10.0), 0.8, 1e-5);
}

TEST(DrillStringSweep, OpenLoopResponseMatchesTheFrequencyResponse) {
  // Linear plant (5.4) with u = 0 and z = sin(2 pi f t) at the bit: the fitted
  // steady-state amplitude of phi1, phi1', phi3, phi3' equals
  // |e_i' (j w I - A)^{-1} Bz| (computed here by a complex solve).
  SpectralSweep<> sw;
  const double f = 2.0;
  const auto s = spectral_sweep_scenario(sw, f);
  const DrillStringPlant<> plant(DrillStringParameters<>{}, s);
  EXPECT_TRUE(plant.is_linear());
  EXPECT_EQ(plant.u_d(), 0.0);
  EXPECT_EQ(plant.initial_error_state().norm(), 0.0);
  auto rhs = [&](double t, const Vec& x, Vec& dx) { plant.rhs(t, x, 0.0, dx); };
  const double h = 1e-3, T = 20.0;
  const int n = static_cast<int>(T / h);
  Vec x = Vec::Zero(9);
  Rk4 rk(9);
  Vec tt(n);
  Mat X(n, 9);
  for (int i = 0; i < n; ++i) {
    rk.step(rhs, i * h, h, x);
    tt(i) = (i + 1) * h;
    X.row(i) = x.transpose();
  }
  const std::complex<double> jw(0.0, 2 * M_PI * f);
  const Eigen::MatrixXcd Mjw = jw * Eigen::MatrixXcd::Identity(9, 9) - plant.A().cast<std::complex<double>>();
  const Eigen::VectorXcd H = Mjw.partialPivLu().solve(plant.Bz().col(0).cast<std::complex<double>>());
  for (int idx : {1, 5, 3, 7}) {
    const double a = steady_state_amplitude<double>(tt, X.col(idx), f, 15.0);
    EXPECT_NEAR(a, std::abs(H(idx)), 1e-4 * std::abs(H(idx))) << "state " << idx;
  }
}

// ---- Bad input -----------------------------------------------------------------

template <typename E, typename F>
void expect_throw_naming(F&& f, const std::string& arg) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one naming " << arg;
  } catch (const E& e) {
    EXPECT_EQ(e.argument(), arg) << e.what();
  }
}

TEST(DrillStringBadInput, ParametersAreValidated) {
  using adastab::InvalidArgument;
  auto with = [](auto mod) {
    DrillStringParameters<> p;
    mod(p);
    return [p] { p.validate(); };
  };
  expect_throw_naming<InvalidArgument>(with([](auto& p) { p.I[3] = 0; }), "params.I[3]");
  expect_throw_naming<InvalidArgument>(with([](auto& p) { p.I[0] = -1; }), "params.I[0]");
  expect_throw_naming<InvalidArgument>(with([](auto& p) { p.k[1] = -200; }), "params.k[1]");
  expect_throw_naming<InvalidArgument>(with([](auto& p) { p.c[2] = -1; }), "params.c[2]");
  expect_throw_naming<InvalidArgument>(with([](auto& p) { p.R_dc = NAN; }), "params.R_dc");
  expect_throw_naming<InvalidArgument>(with([](auto& p) { p.L = 0; }), "params.L");
  expect_throw_naming<InvalidArgument>(with([](auto& p) { p.K_e = INFINITY; }), "params.K_e");
  expect_throw_naming<InvalidArgument>(with([](auto& p) { p.u_min = 300; }), "params.u_min");
  DrillStringParameters<> ok;
  ok.c = {0, 0, 0};
  EXPECT_NO_THROW(ok.validate());
  // Through the plant constructor.
  DrillStringParameters<> bad;
  bad.I[2] = 0;
  expect_throw_naming<InvalidArgument>([&] { (void)DrillStringPlant<>(bad, drill_string_scenario("single_friction")); },
                                       "params.I[2]");
}

TEST(DrillStringBadInput, FrictionAndScenariosAreValidated) {
  using adastab::InvalidArgument;
  auto fr = table_5_3_first_stage();
  fr.omega_c = 0;
  expect_throw_naming<InvalidArgument>([&] { fr.validate(); }, "friction.omega_c");
  fr = table_5_3_first_stage();
  fr.T_C = -1;
  expect_throw_naming<InvalidArgument>([&] { fr.validate(); }, "friction.T_C");
  fr = table_5_3_first_stage();
  fr.c_v = NAN;
  expect_throw_naming<InvalidArgument>([&] { fr.validate(); }, "friction.c_v");

  auto scen = [](auto mod) {
    auto s = drill_string_scenario("switched_friction");
    mod(s);
    return [s] { (void)DrillStringPlant<>(DrillStringParameters<>{}, s); };
  };
  expect_throw_naming<InvalidArgument>(scen([](auto& s) { s.channels[0].schedule.clear(); }),
                                       "scenario.channels[0].schedule");
  expect_throw_naming<InvalidArgument>(scen([](auto& s) { s.channels[0].schedule[0].t_start = 0.5; }),
                                       "scenario.channels[0].schedule[0].t_start");
  expect_throw_naming<InvalidArgument>(scen([](auto& s) { s.channels[0].schedule[1].t_start = 0.0; }),
                                       "scenario.channels[0].schedule[1].t_start");
  expect_throw_naming<InvalidArgument>(scen([](auto& s) { s.channels[0].schedule[1].params.omega_c = -1; }),
                                       "scenario.channels[0].schedule[1].params.omega_c");
  expect_throw_naming<InvalidArgument>(scen([](auto& s) { s.channels[0].body = 4; }), "scenario.channels[0].body");
  expect_throw_naming<InvalidArgument>(scen([](auto& s) { s.channels[0].noise_variance = -1; }),
                                       "scenario.channels[0].noise_variance");
  expect_throw_naming<InvalidArgument>(
      scen([](auto& s) { s.channels[0].noise_variance = 1, s.channels[0].noise_hold = 0; }),
      "scenario.channels[0].noise_hold");
  expect_throw_naming<InvalidArgument>(scen([](auto& s) { s.channels.clear(); }), "scenario.channels");
  expect_throw_naming<InvalidArgument>(scen([](auto& s) { s.duration = 0; }), "scenario.duration");
  expect_throw_naming<InvalidArgument>(scen([](auto& s) { s.omega_d = NAN; }), "scenario.omega_d");
  expect_throw_naming<adastab::DimensionError>(scen([](auto& s) { s.x0 = Vec::Zero(8); }), "scenario.x0");
  // The reference motion needs u_d inside the voltage limits.
  expect_throw_naming<adastab::NotWellPosedError>(scen([](auto& s) { s.omega_d = 100; }), "scenario.omega_d");
  // Unknown name lists the valid ones.
  try {
    drill_string_scenario("single");
    ADD_FAILURE();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "name");
    EXPECT_NE(std::string(e.what()).find("two_frictions"), std::string::npos);
  }
  EXPECT_THROW(drill_string_Bz(DrillStringParameters<>{}, {5}), InvalidArgument);
  EXPECT_THROW(drill_string_static_twist(DrillStringParameters<>{}, {3}, std::vector<double>{}),
               adastab::DimensionError);
  expect_throw_naming<InvalidArgument>([] { thesis_design(0); }, "disturbances");
}

TEST(DrillStringBadInput, SweepIsValidated) {
  using adastab::InvalidArgument;
  auto sweep = [](auto mod) {
    SpectralSweep<> s;
    mod(s);
    return [s] { s.validate(); };
  };
  expect_throw_naming<InvalidArgument>(sweep([](auto& s) { s.f_min = 0; }), "sweep.f_min");
  expect_throw_naming<InvalidArgument>(sweep([](auto& s) { s.f_max = 0.05; }), "sweep.f_max");
  expect_throw_naming<InvalidArgument>(sweep([](auto& s) { s.points = 0; }), "sweep.points");
  expect_throw_naming<InvalidArgument>(sweep([](auto& s) { s.points = 1; }), "sweep.points");
  expect_throw_naming<InvalidArgument>(sweep([](auto& s) { s.amplitude = -1; }), "sweep.amplitude");
  expect_throw_naming<InvalidArgument>(sweep([](auto& s) { s.body = -1; }), "sweep.body");
  expect_throw_naming<InvalidArgument>(sweep([](auto& s) { s.measure_periods_min = 0; }), "sweep.measure_periods_min");
  expect_throw_naming<InvalidArgument>([] { spectral_sweep_scenario(SpectralSweep<>{}, -2.0); }, "f");
  Vec t = Vec::LinSpaced(10, 0, 1), y = Vec::Zero(9);
  expect_throw_naming<adastab::DimensionError>([&] { steady_state_amplitude<double>(t, y, 1.0, 0.0); }, "y");
  y = Vec::Zero(10);
  expect_throw_naming<InvalidArgument>([&] { steady_state_amplitude<double>(t, y, 1.0, 0.95); }, "t");
  expect_throw_naming<InvalidArgument>([&] { steady_state_amplitude<double>(t, y, 0.0, 0.0); }, "f");
}

// ---- Scalar = float compiles and agrees ---------------------------------------------

TEST(DrillStringFloat, CompilesAndAgreesWithDouble) {
  const DrillStringPlant<float> pf(DrillStringParameters<float>{}, drill_string_scenario<float>("switched_friction"));
  const DrillStringPlant<> pd(DrillStringParameters<>{}, drill_string_scenario("switched_friction"));
  Eigen::VectorXf ef = pf.initial_error_state(), df(9);
  Vec dd(9);
  pf.rhs(0.5f, ef, 1.0f, df);
  pd.rhs(0.5, pd.initial_error_state(), 1.0, dd);
  EXPECT_LT((df.cast<double>() - dd).norm(), 1e-4 * dd.norm());
}

}  // namespace
