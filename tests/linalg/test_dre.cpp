// Tests of solve_dre (linalg/riccati.hpp): against a naive long-double
// recursion written out from Eq. (3.29) (transposes corrected), a scalar hand
// recursion, convergence to the DARE solution as the horizon grows, and the
// DARE solution as a fixed point.
#include <gtest/gtest.h>

#include <algorithm>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>

#include "adastab/discretize/zoh.hpp"
#include "adastab/linalg/riccati.hpp"
#include "support/random_systems.hpp"
#include "support/linalg_scalars.hpp"  // long double / float solvers compiled once

namespace {

using adastab::linalg::DreOptions;
using adastab::linalg::RiccatiOptions;
using adastab::linalg::solve_dare;
using adastab::linalg::solve_dre;
using Mat = Eigen::MatrixXd;
using MatL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

struct Sys {
  Mat A, B;
};

Sys discrete_mechanical(int n, int m, unsigned seed, double h = 0.1) {
  std::mt19937 rng(seed);
  const int dof = n / 2;
  const auto ms = adastab::test::mechanical_system(dof, m, rng);
  Mat Ac = Mat::Zero(n, n), Bc = Mat::Zero(n, m);
  Ac.topLeftCorner(2 * dof, 2 * dof) = ms.A;
  Bc.topRows(2 * dof) = ms.B;
  if (n % 2 == 1) {
    Ac(n - 1, n - 1) = -0.5;
    Bc.row(n - 1) = adastab::test::random_gaussian(1, m, rng);
  }
  const auto d = adastab::discretize::zoh(Ac, Bc, h);
  return {d.Ad, d.Bd};
}

TEST(Dre, ScalarHandRecursion) {
  const double a = 1.1, b = 0.4, q = 1.5, r = 0.7, pT = 0.3;
  const int T = 25;
  const auto res = solve_dre(Mat::Constant(1, 1, a), Mat::Constant(1, 1, b), Mat::Constant(1, 1, q),
                             Mat::Constant(1, 1, r), T, Mat::Constant(1, 1, pT));
  ASSERT_EQ(res.K.size(), static_cast<std::size_t>(T));
  double p = pT;
  std::vector<double> k(T);
  for (int i = T - 1; i >= 0; --i) {
    k[i] = b * p * a / (r + b * b * p);
    p = q + a * a * p - a * p * b * k[i];
  }
  for (int i = 0; i < T; ++i) EXPECT_NEAR(res.K[i](0, 0), k[i], 1e-13 * std::abs(k[i]));
  EXPECT_NEAR(res.P0(0, 0), p, 1e-13 * p);
}

TEST(Dre, MatchesNaiveLongDoubleRecursion) {
  const int n = 12, m = 2, T = 60;
  const Sys s = discrete_mechanical(n, m, 81u);
  std::mt19937 rng(1u);
  const Mat Q = adastab::test::random_spd(n, rng);
  const Mat R = adastab::test::random_spd(m, rng);
  const Mat N = 0.05 * adastab::test::random_gaussian(n, m, rng);
  DreOptions<double> o;
  o.N = N;
  o.store_all_P = true;
  const auto res = solve_dre(s.A, s.B, Q, R, T, Mat(Mat::Zero(n, n)), o);
  ASSERT_EQ(res.P.size(), static_cast<std::size_t>(T + 1));
  EXPECT_EQ(res.P[T].norm(), 0.0);
  const MatL A = s.A.cast<long double>(), B = s.B.cast<long double>(), Ql = Q.cast<long double>(),
             Rl = R.cast<long double>(), Nl = N.cast<long double>();
  MatL P = MatL::Zero(n, n);
  for (int k = T - 1; k >= 0; --k) {
    const MatL K = (Rl + B.transpose() * P * B).fullPivLu().solve(MatL(B.transpose() * P * A + Nl.transpose()));
    P = Ql + A.transpose() * P * A - (A.transpose() * P * B + Nl) * K;
    EXPECT_LE(static_cast<double>((res.K[k].cast<long double>() - K).norm() / K.norm()), 1e-12) << k;
    EXPECT_LE(static_cast<double>((res.P[k].cast<long double>() - P).norm() / P.norm()), 1e-12) << k;
    EXPECT_EQ((res.P[k] - res.P[k].transpose()).norm(), 0.0);
  }
  EXPECT_EQ((res.P0 - res.P[0]).norm(), 0.0);
}

TEST(Dre, ConvergesToDareAsHorizonGrows) {
  const int n = 12, m = 1;
  const Sys s = discrete_mechanical(n, m, 83u);
  const Mat Q = Mat::Identity(n, n), R = Mat::Identity(m, m);
  const auto dare = solve_dare(s.A, s.B, Q, R);
  double prev = INFINITY;
  for (int T : {10, 100, 1000, 10000}) {
    const auto res = solve_dre(s.A, s.B, Q, R, T, Mat(Mat::Zero(n, n)));
    const double e = (res.P0 - dare.P).norm() / dare.P.norm();
    const double ek = (res.K[0] - dare.K).norm() / dare.K.norm();
    std::printf("[dre horizon %d] ||P0 - P_dare|| / ||P_dare|| = %.2e, K(0): %.2e\n", T, e, ek);
    // Monotone until both sit at the roundoff floor of the DARE reference.
    EXPECT_LE(e, std::max(prev, 1e-13));
    prev = e;
  }
  EXPECT_LE(prev, 1e-10);
}

TEST(Dre, DareSolutionIsAFixedPoint) {
  const int n = 20, m = 4;
  const Sys s = discrete_mechanical(n, m, 85u);
  const Mat Q = Mat::Identity(n, n), R = Mat::Identity(m, m);
  const auto dare = solve_dare(s.A, s.B, Q, R);
  DreOptions<double> o;
  o.store_all_P = true;
  const auto res = solve_dre(s.A, s.B, Q, R, 500, dare.P, o);
  double worst = 0.0;
  for (std::size_t k = 0; k < res.K.size(); ++k) {
    worst = std::max(worst, (res.P[k] - dare.P).norm() / dare.P.norm());
    EXPECT_LE((res.K[k] - dare.K).norm(), 1e-9 * dare.K.norm()) << k;
  }
  std::printf("[dre fixed point] max_k ||P(k) - P_dare|| / ||P_dare|| = %.2e\n", worst);
  EXPECT_LE(worst, 1e-9);
}

TEST(Dre, CrossTermLimitMatchesDare) {
  const int n = 8, m = 2;
  const Sys s = discrete_mechanical(n, m, 87u);
  std::mt19937 rng(2u);
  const Mat N = 0.1 * adastab::test::random_gaussian(n, m, rng);
  const Mat Q = Mat::Identity(n, n) + N * N.transpose(), R = Mat::Identity(m, m);
  RiccatiOptions<double> ro;
  ro.N = N;
  const auto dare = solve_dare(s.A, s.B, Q, R, ro);
  DreOptions<double> o;
  o.N = N;
  const auto res = solve_dre(s.A, s.B, Q, R, 20000, Mat(Mat::Zero(n, n)), o);
  EXPECT_LE((res.P0 - dare.P).norm(), 1e-9 * dare.P.norm());
  EXPECT_LE((res.K[0] - dare.K).norm(), 1e-9 * dare.K.norm());
}

TEST(Dre, FiniteHorizonNeedsNoStabilisability) {
  Mat A(2, 2);
  A << 1.3, 0, 0, 0.5;  // unstable mode without input
  Mat B(2, 1);
  B << 0, 1;
  const auto res = solve_dre(A, B, Mat(Mat::Identity(2, 2)), Mat(Mat::Identity(1, 1)), 30,
                             Mat(Mat::Zero(2, 2)));
  EXPECT_TRUE(res.P0.allFinite());
  // uncontrolled mode: p = sum_{k<30} 1.3^(2k)
  double p = 0;
  for (int k = 0; k < 30; ++k) p += std::pow(1.3, 2 * k);
  EXPECT_NEAR(res.P0(0, 0), p, 1e-12 * p);
}

// ---- preconditions ----------------------------------------------------------

template <typename E, typename F>
void expect_named(F&& f, const std::string& name) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one naming " << name;
  } catch (const E& e) {
    EXPECT_EQ(e.argument(), name) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

struct Data {
  Mat A, B, Q, R, PT;
};
Data good() {
  const Sys s = discrete_mechanical(4, 1, 89u);
  return {s.A, s.B, Mat::Identity(4, 4), Mat::Identity(1, 1), Mat::Zero(4, 4)};
}

TEST(DrePreconditions, HorizonNotPositive) {
  const Data d = good();
  expect_named<adastab::InvalidArgument>([&] { solve_dre(d.A, d.B, d.Q, d.R, 0, d.PT); }, "horizon");
}
TEST(DrePreconditions, TerminalWrongSize) {
  const Data d = good();
  expect_named<adastab::DimensionError>(
      [&] { solve_dre(d.A, d.B, d.Q, d.R, 5, Mat(Mat::Zero(3, 3))); }, "terminal");
}
TEST(DrePreconditions, TerminalNonFinite) {
  Data d = good();
  d.PT(0, 0) = std::nan("");
  expect_named<adastab::InvalidArgument>([&] { solve_dre(d.A, d.B, d.Q, d.R, 5, d.PT); }, "terminal");
}
TEST(DrePreconditions, TerminalIndefinite) {
  Data d = good();
  d.PT(0, 0) = -1.0;
  expect_named<adastab::InvalidArgument>([&] { solve_dre(d.A, d.B, d.Q, d.R, 5, d.PT); }, "terminal");
}
TEST(DrePreconditions, QIndefinite) {
  Data d = good();
  d.Q(2, 2) = -1.0;
  expect_named<adastab::InvalidArgument>([&] { solve_dre(d.A, d.B, d.Q, d.R, 5, d.PT); }, "Q");
}
TEST(DrePreconditions, RSingular) {
  Data d = good();
  d.R(0, 0) = 0.0;
  expect_named<adastab::InvalidArgument>([&] { solve_dre(d.A, d.B, d.Q, d.R, 5, d.PT); }, "R");
}
TEST(DrePreconditions, Sizes) {
  const Data d = good();
  expect_named<adastab::DimensionError>(
      [&] { solve_dre(d.A, Mat(Mat::Ones(3, 1)), d.Q, d.R, 5, d.PT); }, "B");
  expect_named<adastab::DimensionError>(
      [&] { solve_dre(Mat(Mat::Zero(4, 2)), d.B, d.Q, d.R, 5, d.PT); }, "A");
  DreOptions<double> o;
  o.N = Mat::Zero(2, 1);
  expect_named<adastab::DimensionError>([&] { solve_dre(d.A, d.B, d.Q, d.R, 5, d.PT, o); },
                                        "options.N");
}
TEST(DrePreconditions, NMakesCostIndefinite) {
  const Data d = good();
  DreOptions<double> o;
  o.N = Mat::Zero(4, 1);
  o.N(1, 0) = 3.0;
  expect_named<adastab::InvalidArgument>([&] { solve_dre(d.A, d.B, d.Q, d.R, 5, d.PT, o); },
                                         "options.N");
}

TEST(Dre, FloatSmoke) {
  using MatF = Eigen::MatrixXf;
  const Sys s = discrete_mechanical(6, 1, 91u);
  const auto res = solve_dre(MatF(s.A.cast<float>()), MatF(s.B.cast<float>()),
                             MatF(MatF::Identity(6, 6)), MatF(MatF::Identity(1, 1)), 50,
                             MatF(MatF::Zero(6, 6)));
  const auto ref = solve_dre(s.A, s.B, Mat(Mat::Identity(6, 6)), Mat(Mat::Identity(1, 1)), 50,
                             Mat(Mat::Zero(6, 6)));
  EXPECT_LE((res.P0.cast<double>() - ref.P0).norm(), 1e-4 * ref.P0.norm());
}

}  // namespace
