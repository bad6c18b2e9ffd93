// Tests of adastab::discretize::zoh / zoh_cost (Eq. (3.22), Van Loan 1978).
// Oracles: a fine RK4 integration in long double (10^4 steps per sample) of the
// state equation and of the cost integrals, closed forms (scalar system, double
// integrator), and the semigroup property.
#include <gtest/gtest.h>

#include <adastab/discretize/zoh.hpp>
#include <cmath>
#include <random>

#include "support/random_systems.hpp"
#include "support/linalg_scalars.hpp"  // long double / float solvers compiled once

namespace {

using adastab::discretize::zoh;
using adastab::discretize::zoh_cost;
using Mat = Eigen::MatrixXd;
using LMat = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

double rel_err(const Mat& x, const LMat& ref) {
  const long double den = ref.norm();
  const long double num = (x.cast<long double>() - ref).norm();
  return static_cast<double>(den > 0 ? num / den : num);
}

// Reference Ad, Bd: RK4 on Y' = [[A, B], [0, 0]] Y, Y(0) = I, in long double.
struct RefZoh {
  LMat Ad, Bd;
};
RefZoh rk4_zoh(const Mat& A, const Mat& B, double h, int steps = 10000) {
  const Eigen::Index n = A.rows(), m = B.cols();
  LMat F = LMat::Zero(n + m, n + m);
  F.topLeftCorner(n, n) = A.cast<long double>();
  F.topRightCorner(n, m) = B.cast<long double>();
  const long double dt = static_cast<long double>(h) / steps;
  LMat Y = LMat::Identity(n + m, n + m);
  for (int s = 0; s < steps; ++s) {
    const LMat k1 = F * Y;
    const LMat k2 = F * (Y + dt / 2 * k1);
    const LMat k3 = F * (Y + dt / 2 * k2);
    const LMat k4 = F * (Y + dt * k3);
    Y += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return {Y.topLeftCorner(n, n), Y.topRightCorner(n, m)};
}

// Reference Wd = int_0^h e^{F't} W e^{Ft} dt for several weights W at once:
// RK4 on (Y' = F Y, S' = Y' W Y), in long double.
std::vector<LMat> rk4_cost(const Mat& A, const Mat& B, const std::vector<Mat>& Ws, double h,
                           int steps = 10000) {
  const Eigen::Index n = A.rows(), m = B.cols(), p = n + m;
  LMat F = LMat::Zero(p, p);
  F.topLeftCorner(n, n) = A.cast<long double>();
  F.topRightCorner(n, m) = B.cast<long double>();
  std::vector<LMat> Wl, S;
  for (const auto& W : Ws) {
    Wl.push_back(W.cast<long double>());
    S.push_back(LMat::Zero(p, p));
  }
  const long double dt = static_cast<long double>(h) / steps;
  LMat Y = LMat::Identity(p, p);
  for (int s = 0; s < steps; ++s) {
    const LMat y1 = Y;
    const LMat k1 = F * y1;
    const LMat y2 = Y + dt / 2 * k1;
    const LMat k2 = F * y2;
    const LMat y3 = Y + dt / 2 * k2;
    const LMat k3 = F * y3;
    const LMat y4 = Y + dt * k3;
    const LMat k4 = F * y4;
    for (std::size_t w = 0; w < Ws.size(); ++w) {
      const LMat& W = Wl[w];
      S[w] += dt / 6 *
              (y1.transpose() * W * y1 + 2 * (y2.transpose() * W * y2) +
               2 * (y3.transpose() * W * y3) + y4.transpose() * W * y4);
    }
    Y += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return S;
}
LMat rk4_cost(const Mat& A, const Mat& B, const Mat& W, double h) {
  return rk4_cost(A, B, std::vector<Mat>{W}, h).front();
}

Mat weight(const Mat& Q, const Mat& N, const Mat& R) {
  const Eigen::Index n = Q.rows(), m = R.rows();
  Mat W(n + m, n + m);
  W << Q, N, N.transpose(), R;
  return W;
}

// A mechanical system with one rigid-body mode: K and C lose rank along v, so
// A has a 2x2 Jordan block at 0 (singular A).
adastab::test::MechanicalSystem<double> rigid_body_system(Eigen::Index dof, Eigen::Index inputs,
                                                          std::mt19937& rng) {
  auto sys = adastab::test::mechanical_system(dof, inputs, rng);
  Eigen::VectorXd v = adastab::test::random_gaussian(dof, 1, rng);
  v.normalize();
  const Mat P = Mat::Identity(dof, dof) - v * v.transpose();
  sys.A.bottomLeftCorner(dof, dof) = P * sys.A.bottomLeftCorner(dof, dof) * P;
  sys.A.bottomRightCorner(dof, dof) = P * sys.A.bottomRightCorner(dof, dof) * P;
  return sys;
}

struct Case {
  const char* name;
  Mat A, B;
  double h;
  bool singular;
};

std::vector<Case> reference_cases() {
  std::mt19937 rng(20240611);
  std::vector<Case> cases;
  {
    Mat A = adastab::test::random_gaussian(7, 7, rng) / std::sqrt(7.0);
    Mat B = adastab::test::random_gaussian(7, 2, rng);
    cases.push_back({"random n=7", A, B, 0.1, false});
  }
  {
    auto sys = adastab::test::mechanical_system(6, 3, rng);
    cases.push_back({"mechanical dof=6", sys.A, sys.B, 0.01, false});
    cases.push_back({"mechanical dof=6 h=0.5", sys.A, sys.B, 0.5, false});
  }
  {
    auto sys = rigid_body_system(5, 2, rng);
    cases.push_back({"rigid body dof=5", sys.A, sys.B, 0.05, true});
  }
  {
    Mat A(2, 2);
    A << 0, 1, 0, 0;
    Mat B(2, 1);
    B << 0, 1;
    cases.push_back({"double integrator", A, B, 0.3, true});
  }
  return cases;
}

TEST(Zoh, MatchesFineRk4Integration) {
  for (const auto& c : reference_cases()) {
    SCOPED_TRACE(c.name);
    EXPECT_EQ(Eigen::FullPivLU<Mat>(c.A).rank() < c.A.rows(), c.singular);
    const auto r = zoh(c.A, c.B, c.h);
    const auto ref = rk4_zoh(c.A, c.B, c.h);
    EXPECT_LT(rel_err(r.Ad, ref.Ad), 1e-14);
    EXPECT_LT(rel_err(r.Bd, ref.Bd), 1e-14);
    EXPECT_EQ(r.Bzd.rows(), c.A.rows());
    EXPECT_EQ(r.Bzd.cols(), 0);
  }
}

TEST(Zoh, TrajectoryWithConstantInputMatchesRk4) {
  std::mt19937 rng(7);
  auto sys = rigid_body_system(4, 2, rng);
  const Eigen::VectorXd x0 = adastab::test::random_gaussian(8, 1, rng);
  const Eigen::VectorXd u = adastab::test::random_gaussian(2, 1, rng);
  const double h = 0.02;
  const auto r = zoh(sys.A, sys.B, h);
  const Eigen::VectorXd x1 = r.Ad * x0 + r.Bd * u;

  const LMat A = sys.A.cast<long double>();
  const Eigen::Matrix<long double, Eigen::Dynamic, 1> bu = (sys.B * u).cast<long double>();
  Eigen::Matrix<long double, Eigen::Dynamic, 1> x = x0.cast<long double>();
  const int steps = 10000;
  const long double dt = static_cast<long double>(h) / steps;
  auto f = [&](const Eigen::Matrix<long double, Eigen::Dynamic, 1>& y) {
    return Eigen::Matrix<long double, Eigen::Dynamic, 1>(A * y + bu);
  };
  for (int s = 0; s < steps; ++s) {
    const auto k1 = f(x);
    const auto k2 = f(x + dt / 2 * k1);
    const auto k3 = f(x + dt / 2 * k2);
    const auto k4 = f(x + dt * k3);
    x += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  EXPECT_LT(rel_err(x1, x), 1e-14);
}

TEST(Zoh, ScalarClosedForm) {
  for (double a : {-3.0, -0.2, 1e-7, 0.7, 2.5}) {
    SCOPED_TRACE(a);
    const double b = 1.7, h = 0.1;
    Mat A(1, 1), B(1, 1);
    A << a;
    B << b;
    const auto r = zoh(A, B, h);
    const long double al = a, hl = h;
    const long double ad = std::exp(al * hl);
    const long double bd = std::expm1(al * hl) / al * b;
    EXPECT_NEAR(r.Ad(0, 0), static_cast<double>(ad), 1e-15 * std::abs(static_cast<double>(ad)));
    EXPECT_NEAR(r.Bd(0, 0), static_cast<double>(bd), 2e-15 * std::abs(static_cast<double>(bd)));
  }
}

TEST(Zoh, DoubleIntegratorClosedForm) {
  Mat A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  for (double h : {1e-3, 0.1, 1.0, 10.0}) {
    SCOPED_TRACE(h);
    const auto r = zoh(A, B, h);
    Mat Ad(2, 2), Bd(2, 1);
    Ad << 1, h, 0, 1;
    Bd << h * h / 2, h;
    EXPECT_LT((r.Ad - Ad).norm(), 1e-15 * Ad.norm());
    EXPECT_LT((r.Bd - Bd).norm(), 1e-15 * Bd.norm());
  }
}

TEST(Zoh, SemigroupProperty) {
  std::mt19937 rng(11);
  std::vector<adastab::test::MechanicalSystem<double>> systems = {
      adastab::test::mechanical_system(8, 3, rng), rigid_body_system(6, 2, rng)};
  for (const auto& sys : systems) {
    for (double h : {0.01, 0.2, 1.0}) {
      SCOPED_TRACE(h);
      const auto full = zoh(sys.A, sys.B, h);
      const auto half = zoh(sys.A, sys.B, h / 2);
      const Mat Ad2 = half.Ad * half.Ad;
      const Mat Bd2 = half.Ad * half.Bd + half.Bd;
      EXPECT_LT((full.Ad - Ad2).norm(), 1e-13 * full.Ad.norm());
      EXPECT_LT((full.Bd - Bd2).norm(), 1e-13 * full.Bd.norm());
    }
  }
}

TEST(Zoh, DisturbanceInputOverload) {
  std::mt19937 rng(3);
  auto sys = rigid_body_system(5, 2, rng);
  // Disturbance input in very different units: the balancing must keep both accurate.
  const Mat Bz = 1e6 * adastab::test::random_gaussian(10, 1, rng);
  const double h = 0.01;
  const auto r = zoh(sys.A, sys.B, Bz, h);
  const auto ref_u = rk4_zoh(sys.A, sys.B, h);
  const auto ref_z = rk4_zoh(sys.A, Bz, h);
  EXPECT_LT(rel_err(r.Ad, ref_u.Ad), 1e-14);
  EXPECT_LT(rel_err(r.Bd, ref_u.Bd), 1e-14);
  EXPECT_LT(rel_err(r.Bzd, ref_z.Bd), 1e-14);
  const auto plain = zoh(sys.A, sys.B, h);
  EXPECT_LT((plain.Bd - r.Bd).norm(), 1e-14 * plain.Bd.norm());
}

TEST(Zoh, LargeInputMatrixDoesNotDegradeAd) {
  std::mt19937 rng(5);
  auto sys = adastab::test::mechanical_system(5, 2, rng);
  const Mat B = 1e10 * sys.B;
  const double h = 0.05;
  const auto r = zoh(sys.A, B, h);
  const auto ref = rk4_zoh(sys.A, sys.B, h);
  EXPECT_LT(rel_err(r.Ad, ref.Ad), 1e-14);
  EXPECT_LT(rel_err(r.Bd / 1e10, ref.Bd), 1e-14);
}

// A storey with a hydraulic actuator (the building of thesis Sec. 5.2, Eqs.
// (5.36)-(5.44)) in mixed units: x = [q (m); q' (m/s); f_a / s_f], s_f = 1 N
// (SI, entries of A from 1 to 5.8e9) or 1e6 N (MN, well scaled). The two are
// similar, x_SI = T x_MN with T = diag(1, 1, 1e6), so the exact results are
// Ad_SI = T Ad_MN T^-1, Bd_SI = T Bd_MN. Oracle: long-double RK4 of the MN
// model; the SI model must reproduce it through T (state balancing).
struct ActuatedStorey {
  Mat A, B;
};
ActuatedStorey actuated_storey(double force_unit) {
  const double m = 1.0e5, k = 1.0e8, c = 2.0e5, a1 = 5.813e9, a2 = 5.464e7, a3 = 1.621e3;
  Mat A(3, 3), B = Mat::Zero(3, 1);
  A << 0, 1, 0,                                   //
      -k / m, -c / m, 6 * force_unit / m,         //
      -a1 / force_unit, -a2 / force_unit, -a3;
  B(2, 0) = a1 / force_unit;
  return {A, B};
}

TEST(Zoh, MixedUnitsStateIsBalanced) {
  const auto si = actuated_storey(1.0), mn = actuated_storey(1.0e6);
  const Eigen::Vector3d t(1.0, 1.0, 1.0e6);
  for (double h : {1e-4, 1e-3, 1e-2}) {
    const auto ref = rk4_zoh(mn.A, mn.B, h, 40000);
    const auto r = zoh(si.A, si.B, h);
    const Mat Ad_mn = t.cwiseInverse().asDiagonal() * r.Ad * t.asDiagonal();
    const Mat Bd_mn = t.cwiseInverse().asDiagonal() * r.Bd;
    // Row by row: the displacement rows are the small entries an unbalanced
    // exponential loses (3 % at h = 1e-4 before balancing).
    for (Eigen::Index i = 0; i < 3; ++i) {
      EXPECT_LT(rel_err(Ad_mn.row(i), ref.Ad.row(i)), 1e-12) << "Ad row " << i << ", h = " << h;
      EXPECT_LT(rel_err(Bd_mn.row(i), ref.Bd.row(i)), 1e-12) << "Bd row " << i << ", h = " << h;
    }
  }
}

TEST(ZohCost, MixedUnitsStateIsBalanced) {
  // x'Qx with Q_SI = T^-1 Q_MN T^-1 is the same cost, so Qd_SI = T^-1 Qd_MN T^-1.
  const auto si = actuated_storey(1.0), mn = actuated_storey(1.0e6);
  const Eigen::Vector3d t(1.0, 1.0, 1.0e6);
  Mat Q_mn(3, 3);
  Q_mn << 5e7, 0, 0, 0, 5e4, 0, 0, 0, 1.0;
  const Mat Q_si = t.cwiseInverse().asDiagonal() * Q_mn * t.cwiseInverse().asDiagonal();
  const Mat R = Mat::Identity(1, 1);
  const double h = 1e-3;
  const auto a = zoh_cost(mn.A, mn.B, Q_mn, R, h);
  const auto b = zoh_cost(si.A, si.B, Q_si, R, h);
  const Mat Qd_mn_from_si = t.asDiagonal() * b.Qd * t.asDiagonal();
  const Mat Nd_mn_from_si = t.asDiagonal() * b.Nd;
  EXPECT_LT((Qd_mn_from_si - a.Qd).norm() / a.Qd.norm(), 1e-12);
  EXPECT_LT((Nd_mn_from_si - a.Nd).norm() / a.Nd.norm(), 1e-12);
  EXPECT_LT(std::abs(b.Rd(0, 0) - a.Rd(0, 0)) / a.Rd(0, 0), 1e-12);
  EXPECT_LT((t.cwiseInverse().asDiagonal() * b.Ad * t.asDiagonal() - a.Ad).norm() / a.Ad.norm(), 1e-12);
}

TEST(ZohCost, MatchesFineRk4Integration) {
  std::mt19937 rng(99);
  for (const auto& c : reference_cases()) {
    SCOPED_TRACE(c.name);
    const Eigen::Index n = c.A.rows(), m = c.B.cols();
    const Mat Q = adastab::test::random_spd(n, rng);
    const Mat R = adastab::test::random_spd(m, rng);
    const Mat N = 0.1 * adastab::test::random_gaussian(n, m, rng);
    const auto r = zoh_cost(c.A, c.B, Q, R, N, c.h);
    const auto refs =
        rk4_cost(c.A, c.B, std::vector<Mat>{weight(Q, N, R), weight(Q, Mat::Zero(n, m), R)}, c.h);
    const LMat& Wd = refs[0];
    const LMat& Wd0 = refs[1];
    EXPECT_LT(rel_err(r.Qd, Wd.topLeftCorner(n, n)), 1e-13);
    EXPECT_LT(rel_err(r.Nd, Wd.topRightCorner(n, m)), 1e-13);
    EXPECT_LT(rel_err(r.Rd, Wd.bottomRightCorner(m, m)), 1e-13);
    EXPECT_EQ((r.Qd - r.Qd.transpose()).norm(), 0.0);
    EXPECT_EQ((r.Rd - r.Rd.transpose()).norm(), 0.0);
    const auto ref = rk4_zoh(c.A, c.B, c.h);
    EXPECT_LT(rel_err(r.Ad, ref.Ad), 1e-14);
    EXPECT_LT(rel_err(r.Bd, ref.Bd), 1e-14);

    // Without N: Nd is the cross term generated by Q alone.
    const auto r0 = zoh_cost(c.A, c.B, Q, R, c.h);
    EXPECT_LT(rel_err(r0.Qd, Wd0.topLeftCorner(n, n)), 1e-13);
    EXPECT_LT(rel_err(r0.Nd, Wd0.topRightCorner(n, m)), 1e-13);
    EXPECT_LT(rel_err(r0.Rd, Wd0.bottomRightCorner(m, m)), 1e-13);
  }
}

TEST(ZohCost, LargeWeightsAreBalanced) {
  std::mt19937 rng(17);
  auto sys = adastab::test::mechanical_system(4, 2, rng);
  const Mat Q = 1e8 * adastab::test::random_spd(8, rng);
  const Mat R = 1e-6 * Mat::Identity(2, 2);
  const double h = 0.01;
  const auto r = zoh_cost(sys.A, sys.B, Q, R, h);
  const LMat Wd = rk4_cost(sys.A, sys.B, weight(Q, Mat::Zero(8, 2), R), h);
  EXPECT_LT(rel_err(r.Qd, Wd.topLeftCorner(8, 8)), 1e-13);
  EXPECT_LT(rel_err(r.Nd, Wd.topRightCorner(8, 2)), 1e-13);
  EXPECT_LT(rel_err(r.Rd, Wd.bottomRightCorner(2, 2)), 1e-12);
}

TEST(ZohCost, ScalarClosedForm) {
  for (double a : {-2.0, -0.3, 0.5, 1.5}) {
    SCOPED_TRACE(a);
    const double b = 0.8, q = 3.0, rr = 0.25, h = 0.2;
    Mat A(1, 1), B(1, 1), Q(1, 1), R(1, 1);
    A << a;
    B << b;
    Q << q;
    R << rr;
    const auto r = zoh_cost(A, B, Q, R, h);
    const long double al = a, hl = h;
    const long double e1 = std::expm1(al * hl) / al;       // int e^{at}
    const long double e2 = std::expm1(2 * al * hl) / (2 * al);  // int e^{2at}
    const long double qd = q * e2;
    const long double nd = q * b / al * (e2 - e1);
    const long double rd = rr * hl + q * b * b / (al * al) * (e2 - 2 * e1 + hl);
    EXPECT_NEAR(r.Qd(0, 0), static_cast<double>(qd), 1e-14 * static_cast<double>(qd));
    EXPECT_NEAR(r.Nd(0, 0), static_cast<double>(nd), 1e-13 * std::abs(static_cast<double>(nd)));
    EXPECT_NEAR(r.Rd(0, 0), static_cast<double>(rd), 1e-14 * static_cast<double>(rd));
  }
}

TEST(ZohCost, DoubleIntegratorClosedForm) {
  Mat A(2, 2), B(2, 1), Q = Mat::Identity(2, 2), R(1, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  const double r = 0.5;
  R << r;
  for (double h : {0.01, 0.3, 2.0}) {
    SCOPED_TRACE(h);
    const auto c = zoh_cost(A, B, Q, R, h);
    Mat Qd(2, 2), Nd(2, 1), Rd(1, 1);
    Qd << h, h * h / 2, h * h / 2, h * h * h / 3 + h;
    Nd << h * h * h / 6, std::pow(h, 4) / 8 + h * h / 2;
    Rd << r * h + std::pow(h, 5) / 20 + h * h * h / 3;
    EXPECT_LT((c.Qd - Qd).norm(), 1e-14 * Qd.norm());
    EXPECT_LT((c.Nd - Nd).norm(), 1e-14 * Nd.norm());
    EXPECT_LT((c.Rd - Rd).norm(), 1e-14 * Rd.norm());
    Mat Ad(2, 2), Bd(2, 1);
    Ad << 1, h, 0, 1;
    Bd << h * h / 2, h;
    EXPECT_LT((c.Ad - Ad).norm(), 1e-15 * Ad.norm());
    EXPECT_LT((c.Bd - Bd).norm(), 1e-15 * Bd.norm());
  }
}

template <typename E, typename F>
void expect_throw_named(F&& f, const std::string& argument) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one naming '" << argument << "'";
  } catch (const E& e) {
    EXPECT_EQ(e.argument(), argument) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

TEST(Zoh, PreconditionsThrow) {
  using adastab::DimensionError;
  using adastab::InvalidArgument;
  const Mat A = Mat::Identity(3, 3), B = Mat::Ones(3, 2), Bz = Mat::Ones(3, 1);
  const Mat Q = Mat::Identity(3, 3), R = Mat::Identity(2, 2), N = Mat::Zero(3, 2);
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Mat Anan = A;
  Anan(1, 2) = nan;
  Mat Binf = B;
  Binf(0, 0) = inf;

  // h
  for (double h : {0.0, -0.1, inf, nan}) {
    expect_throw_named<InvalidArgument>([&] { zoh(A, B, h); }, "h");
    expect_throw_named<InvalidArgument>([&] { zoh(A, B, Bz, h); }, "h");
    expect_throw_named<InvalidArgument>([&] { zoh_cost(A, B, Q, R, h); }, "h");
    expect_throw_named<InvalidArgument>([&] { zoh_cost(A, B, Q, R, N, h); }, "h");
  }
  // A
  expect_throw_named<DimensionError>([&] { zoh(Mat::Ones(3, 2), B, 0.1); }, "A");
  expect_throw_named<DimensionError>([&] { zoh(Mat(0, 0), Mat(0, 1), 0.1); }, "A");
  expect_throw_named<InvalidArgument>([&] { zoh(Anan, B, 0.1); }, "A");
  expect_throw_named<InvalidArgument>([&] { zoh_cost(Anan, B, Q, R, 0.1); }, "A");
  // B, Bz
  expect_throw_named<DimensionError>([&] { zoh(A, Mat::Ones(2, 2), 0.1); }, "B");
  expect_throw_named<InvalidArgument>([&] { zoh(A, Binf, 0.1); }, "B");
  expect_throw_named<DimensionError>([&] { zoh(A, B, Mat::Ones(4, 1), 0.1); }, "Bz");
  Mat Bznan = Bz;
  Bznan(2, 0) = nan;
  expect_throw_named<InvalidArgument>([&] { zoh(A, B, Bznan, 0.1); }, "Bz");
  expect_throw_named<DimensionError>([&] { zoh_cost(A, Mat::Ones(4, 2), Q, R, 0.1); }, "B");
  // Q, R, N
  expect_throw_named<DimensionError>([&] { zoh_cost(A, B, Mat::Identity(2, 2), R, 0.1); }, "Q");
  expect_throw_named<DimensionError>([&] { zoh_cost(A, B, Q, Mat::Identity(3, 3), 0.1); }, "R");
  expect_throw_named<DimensionError>([&] { zoh_cost(A, B, Q, R, Mat::Zero(2, 3), 0.1); }, "N");
  Mat Qns = Q;
  Qns(0, 1) = 0.5;
  expect_throw_named<InvalidArgument>([&] { zoh_cost(A, B, Qns, R, 0.1); }, "Q");
  Mat Rns = R;
  Rns(1, 0) = 0.5;
  expect_throw_named<InvalidArgument>([&] { zoh_cost(A, B, Q, Rns, 0.1); }, "R");
  Mat Qnan = Q;
  Qnan(0, 0) = nan;
  expect_throw_named<InvalidArgument>([&] { zoh_cost(A, B, Qnan, R, 0.1); }, "Q");
  Mat Rinf = R;
  Rinf(0, 0) = inf;
  expect_throw_named<InvalidArgument>([&] { zoh_cost(A, B, Q, Rinf, 0.1); }, "R");
  Mat Nnan = N;
  Nnan(0, 0) = nan;
  expect_throw_named<InvalidArgument>([&] { zoh_cost(A, B, Q, R, Nnan, 0.1); }, "N");
}

TEST(Zoh, ZeroInputColumnsAllowed) {
  const Mat A = -Mat::Identity(2, 2);
  const auto r = zoh(A, Mat(2, 0), 0.5);
  EXPECT_NEAR(r.Ad(0, 0), std::exp(-0.5), 1e-16);
  EXPECT_EQ(r.Bd.cols(), 0);
}

TEST(Zoh, LongDoubleAgainstRk4) {
  std::mt19937 rng(23);
  auto sys = rigid_body_system(3, 1, rng);
  const long double h = 0.05L;
  const auto r = zoh(sys.A.cast<long double>().eval(), sys.B.cast<long double>().eval(), h);
  const auto ref = rk4_zoh(sys.A, sys.B, 0.05, 20000);
  // Well below double precision (2.2e-16); the RK4 reference itself carries
  // long double roundoff of ~1e-17 after 20000 steps.
  EXPECT_LT(static_cast<double>((r.Ad - ref.Ad).norm() / ref.Ad.norm()), 1e-16);
  EXPECT_LT(static_cast<double>((r.Bd - ref.Bd).norm() / ref.Bd.norm()), 1e-16);
}

TEST(Zoh, FloatSmoke) {
  std::mt19937 rng(29);
  auto sys = adastab::test::mechanical_system<float>(3, 1, rng);
  const Eigen::MatrixXf Bz = Eigen::MatrixXf::Ones(6, 1);
  const auto r = zoh(sys.A, sys.B, Bz, 0.01f);
  const auto ref = rk4_zoh(sys.A.cast<double>(), sys.B.cast<double>(), 0.01);
  EXPECT_LT(rel_err(r.Ad.cast<double>(), ref.Ad), 1e-6);
  EXPECT_LT(rel_err(r.Bd.cast<double>(), ref.Bd), 1e-6);
  const Eigen::MatrixXf Q = Eigen::MatrixXf::Identity(6, 6), R = Eigen::MatrixXf::Identity(1, 1);
  const auto c = zoh_cost(sys.A, sys.B, Q, R, 0.01f);
  EXPECT_TRUE(c.Qd.allFinite());
  EXPECT_NEAR(c.Rd(0, 0), 0.01f, 1e-4f);
  EXPECT_THROW(zoh(sys.A, sys.B, -1.0f), adastab::InvalidArgument);
}

}  // namespace
