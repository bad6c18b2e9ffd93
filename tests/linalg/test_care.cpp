// Tests of solve_care (linalg/riccati.hpp) against oracles that are not the
// solver: closed forms, an independently coded residual, the HJB optimality
// conditions, the cost integral through a Kronecker-product Lyapunov solve,
// the cross-term transformation, and a reference refined in long double.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>

#include "adastab/linalg/lyapunov.hpp"
#include "adastab/linalg/riccati.hpp"
#include "support/random_systems.hpp"
#include "support/linalg_scalars.hpp"  // long double / float solvers compiled once

namespace {

using adastab::linalg::RiccatiOptions;
using adastab::linalg::solve_care;
using Mat = Eigen::MatrixXd;
using MatL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

struct Sys {
  Mat A, B;
};

// Continuous mechanical system of n states: [[0, I], [-K, -C]] with floor(n/2)
// DOF (tests/support/random_systems.hpp) plus, for odd n, one extra stable
// first-order mode (pole -0.5, random input row).
Sys mechanical(int n, int m, unsigned seed) {
  std::mt19937 rng(seed);
  const int dof = n / 2;
  const auto ms = adastab::test::mechanical_system(dof, m, rng);
  Mat A = Mat::Zero(n, n), B = Mat::Zero(n, m);
  A.topLeftCorner(2 * dof, 2 * dof) = ms.A;
  B.topRows(2 * dof) = ms.B;
  if (n % 2 == 1) {
    A(n - 1, n - 1) = -0.5;
    B.row(n - 1) = adastab::test::random_gaussian(1, m, rng);
  }
  return {A, B};
}

template <typename M>
typename M::Scalar residual(const M& A, const M& B, const M& Q, const M& R, const M& P,
                            const M& N = M()) {
  using S = typename M::Scalar;
  const M Nn = N.size() ? N : M::Zero(A.rows(), B.cols());
  const M T = B.transpose() * P + Nn.transpose();
  const M Mt = T.transpose() * R.fullPivLu().solve(T);
  const M PA = P * A;
  const M Res = PA.transpose() + PA - Mt + Q;
  const S d = Q.norm() + 2 * PA.norm() + Mt.norm();
  return Res.norm() / d;
}

double max_real_cl(const Mat& A, const Mat& B, const Mat& K) {
  Eigen::EigenSolver<Mat> es(A - B * K, false);
  return es.eigenvalues().real().maxCoeff();
}

// Reference: Kleinman steps in long double from the double solution.
MatL reference_long_double(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& P0) {
  const MatL Al = A.cast<long double>(), Bl = B.cast<long double>(), Ql = Q.cast<long double>(),
             Rl = R.cast<long double>();
  MatL P = P0.cast<long double>();
  for (int s = 0; s < 3; ++s) {
    const MatL K = Rl.fullPivLu().solve(MatL(Bl.transpose() * P));
    MatL Res = Al.transpose() * P + P * Al - P * Bl * K + Ql;
    Res = MatL((Res + Res.transpose()) / 2.0L);
    const MatL X = adastab::linalg::solve_lyapunov(MatL(Al - Bl * K), Res);
    P += X;
    P = MatL((P + P.transpose()) / 2.0L);
  }
  return P;
}

TEST(Care, ScalarClosedForm) {
  for (double a : {-2.0, 0.0, 1.5}) {
    const double b = 0.7, q = 2.0, r = 3.0;
    const double p = r * (a + std::sqrt(a * a + q * b * b / r)) / (b * b);
    const auto res = solve_care(Mat::Constant(1, 1, a), Mat::Constant(1, 1, b),
                                Mat::Constant(1, 1, q), Mat::Constant(1, 1, r));
    EXPECT_NEAR(res.P(0, 0), p, 1e-13 * p) << "a = " << a;
    EXPECT_NEAR(res.K(0, 0), b * p / r, 1e-13 * (b * p / r));
    EXPECT_LT(res.closed_loop_eigenvalues(0).real(), 0.0);
  }
}

TEST(Care, DoubleIntegratorClosedForm) {
  Mat A(2, 2);
  A << 0, 1, 0, 0;
  Mat B(2, 1);
  B << 0, 1;
  const auto res = solve_care(A, B, Mat(Mat::Identity(2, 2)), Mat(Mat::Identity(1, 1)));
  Mat P(2, 2);
  P << std::sqrt(3.0), 1, 1, std::sqrt(3.0);
  EXPECT_LE((res.P - P).norm(), 1e-14 * P.norm());
  Mat K(1, 2);
  K << 1, std::sqrt(3.0);
  EXPECT_LE((res.K - K).norm(), 1e-14 * K.norm());
}

// The Hamiltonian Schur method on its own (the fallback path), on the same
// closed form and on a cross-term problem against the doubling.
TEST(Care, HamiltonianSchurMethodClosedFormAndAgreement) {
  Mat A(2, 2);
  A << 0, 1, 0, 0;
  Mat B(2, 1);
  B << 0, 1;
  RiccatiOptions<double> o;
  o.method = adastab::linalg::RiccatiMethod::HamiltonianSchur;
  const auto res = solve_care(A, B, Mat(Mat::Identity(2, 2)), Mat(Mat::Identity(1, 1)), o);
  EXPECT_EQ(res.method, adastab::linalg::RiccatiMethod::HamiltonianSchur);
  EXPECT_TRUE(res.fallback_reason.empty());
  Mat P(2, 2);
  P << std::sqrt(3.0), 1, 1, std::sqrt(3.0);
  EXPECT_LE((res.P - P).norm(), 1e-14 * P.norm());
  const Sys s = mechanical(12, 3, 73u);
  std::mt19937 rng(74);
  Mat N = 0.05 * adastab::test::random_gaussian(12, 3, rng);
  RiccatiOptions<double> od;
  od.N = N;
  od.method = adastab::linalg::RiccatiMethod::Doubling;
  o.N = N;
  const Mat Q = Mat::Identity(12, 12), R = Mat::Identity(3, 3);
  const auto d = solve_care(s.A, s.B, Q, R, od);
  const auto h = solve_care(s.A, s.B, Q, R, o);
  EXPECT_LE((d.P - h.P).norm(), 1e-11 * d.P.norm());
}

TEST(Care, ScalarCrossTermClosedForm) {
  // 2ap - (pb + n)^2 / r + q = 0  ->  b^2 p^2 + (2bn - 2ar) p + n^2 - qr = 0.
  const double a = 0.5, b = 1.0, q = 3.0, r = 1.0, nn = 0.5;
  const double c1 = 2 * b * nn - 2 * a * r, c0 = nn * nn - q * r;
  const double p = (-c1 + std::sqrt(c1 * c1 - 4 * b * b * c0)) / (2 * b * b);
  RiccatiOptions<double> o;
  o.N = Mat::Constant(1, 1, nn);
  const auto res = solve_care(Mat::Constant(1, 1, a), Mat::Constant(1, 1, b), Mat::Constant(1, 1, q),
                              Mat::Constant(1, 1, r), o);
  EXPECT_NEAR(res.P(0, 0), p, 1e-13 * p);
  EXPECT_NEAR(res.K(0, 0), (b * p + nn) / r, 1e-13);
}

class CareMechanical : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(CareMechanical, ResidualStabilityAndSymmetry) {
  const int n = GetParam().first, m = GetParam().second;
  const Sys s = mechanical(n, m, 3000u + static_cast<unsigned>(n));
  std::mt19937 rng(13u + static_cast<unsigned>(n));
  const Mat Q = Mat::Identity(n, n);
  const Mat R = adastab::test::random_spd(m, rng);
  const auto res = solve_care(s.A, s.B, Q, R);
  const double rr = residual(s.A, s.B, Q, R, res.P);
  const double re = max_real_cl(s.A, s.B, res.K);
  std::printf("[care n=%d m=%d] iterations %d, refinement %d, residual (solver) %.2e, (independent) "
              "%.2e, closed-loop max Re %.6f\n",
              n, m, res.iterations, res.refinement_steps, res.relative_residual, rr, re);
  EXPECT_LE(rr, 1e-11);
  EXPECT_LE(res.relative_residual, 1e-11);
  EXPECT_LT(re, 0.0);
  EXPECT_EQ((res.P - res.P.transpose()).norm(), 0.0);
  Eigen::SelfAdjointEigenSolver<Mat> es(res.P, Eigen::EigenvaluesOnly);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  const Mat K = R.ldlt().solve(s.B.transpose() * res.P);
  EXPECT_LE((K - res.K).norm(), 1e-10 * K.norm());
}

INSTANTIATE_TEST_SUITE_P(Sizes, CareMechanical,
                         ::testing::Values(std::make_pair(4, 1), std::make_pair(12, 1),
                                           std::make_pair(20, 4), std::make_pair(60, 20),
                                           std::make_pair(69, 20), std::make_pair(200, 20)));

class CareForward : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(CareForward, ForwardErrorAgainstLongDoubleReference) {
  const int n = GetParam().first, m = GetParam().second;
  const Sys s = mechanical(n, m, 4000u + static_cast<unsigned>(n));
  std::mt19937 rng(17u + static_cast<unsigned>(n));
  const Mat Q = Mat::Identity(n, n);
  const Mat R = adastab::test::random_spd(m, rng);
  const auto res = solve_care(s.A, s.B, Q, R);
  const MatL Pref = reference_long_double(s.A, s.B, Q, R, res.P);
  const long double rref = residual<MatL>(s.A.cast<long double>(), s.B.cast<long double>(),
                                          Q.cast<long double>(), R.cast<long double>(), Pref);
  const double fe = static_cast<double>((res.P.cast<long double>() - Pref).norm() / Pref.norm());
  std::printf("[care n=%d m=%d] forward error %.2e (reference residual %.2Le)\n", n, m, fe, rref);
  EXPECT_LE(rref, 1e-16L);
  EXPECT_LE(fe, 1e-10);
}

INSTANTIATE_TEST_SUITE_P(Sizes, CareForward,
                         ::testing::Values(std::make_pair(4, 1), std::make_pair(12, 1),
                                           std::make_pair(20, 4), std::make_pair(60, 20),
                                           std::make_pair(69, 20)));

TEST(Care, HjbAndCostIntegralByKroneckerSolve) {
  const int n = 6, m = 2;
  const Sys s = mechanical(n, m, 61u);
  const Mat Q = Mat::Identity(n, n), R = 0.5 * Mat::Identity(m, m);
  const auto res = solve_care(s.A, s.B, Q, R);
  // HJB: H(x, u) = x'Qx + u'Ru + 2 x'P(Ax + Bu) is 0 at u = -Kx and stationary.
  std::mt19937 rng(19u);
  for (int t = 0; t < 5; ++t) {
    const Eigen::VectorXd x = adastab::test::random_gaussian(n, 1, rng);
    const Eigen::VectorXd u = -res.K * x;
    const double h = x.dot(Q * x) + u.dot(R * u) + 2 * x.dot(res.P * (s.A * x + s.B * u));
    EXPECT_NEAR(h, 0.0, 1e-12 * x.dot(res.P * x));
    EXPECT_LE((R * u + s.B.transpose() * res.P * x).norm(), 1e-12 * x.norm() * res.P.norm());
  }
  // Cost of u = -Kx from x0: x0' Y x0 with Acl'Y + Y Acl + Q + K'RK = 0,
  // solved by Kronecker products (no Riccati or Bartels-Stewart code).
  const Mat Acl = s.A - s.B * res.K;
  const Mat I = Mat::Identity(n, n);
  // vec(Acl'Y + Y Acl) = (I kron Acl' + Acl' kron I) vec(Y), column-major vec.
  Mat Lk = Mat::Zero(n * n, n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (i == j) Lk.block(j * n, j * n, n, n) += Acl.transpose();
      Lk.block(i * n, j * n, n, n) += Acl(j, i) * I;
    }
  const Mat C = Q + res.K.transpose() * R * res.K;
  const Eigen::VectorXd y = Lk.fullPivLu().solve(-Eigen::Map<const Eigen::VectorXd>(C.data(), n * n));
  const Mat Y = Eigen::Map<const Mat>(y.data(), n, n);
  EXPECT_LE((Y - res.P).norm(), 1e-11 * res.P.norm());
}

TEST(Care, CrossTermAgainstTransformedProblem) {
  const int n = 12, m = 3;
  const Sys s = mechanical(n, m, 63u);
  std::mt19937 rng(23u);
  const Mat R = adastab::test::random_spd(m, rng);
  const Mat N = 0.1 * adastab::test::random_gaussian(n, m, rng);
  const Mat Q = Mat::Identity(n, n) + N * R.ldlt().solve(N.transpose());
  RiccatiOptions<double> o;
  o.N = N;
  const auto res = solve_care(s.A, s.B, Q, R, o);
  EXPECT_LE(residual(s.A, s.B, Q, R, res.P, N), 1e-12);
  const Mat RiNt = R.ldlt().solve(N.transpose());
  const auto ref = solve_care(Mat(s.A - s.B * RiNt), s.B, Mat(Q - N * RiNt), R);
  EXPECT_LE((res.P - ref.P).norm(), 1e-11 * ref.P.norm());
  EXPECT_LE((res.K - (ref.K + RiNt)).norm(), 1e-10 * res.K.norm());
  EXPECT_LT(max_real_cl(s.A, s.B, res.K), 0.0);
}

TEST(Care, UnstableOpenLoop) {
  // Inverted pendulum on a cart (linearised): positive real eigenvalue.
  Mat A(4, 4);
  A << 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 0, 0, 21.6, 0;
  Mat B(4, 1);
  B << 0, 1, 0, -2;
  const auto res = solve_care(A, B, Mat(Mat::Identity(4, 4)), Mat(Mat::Identity(1, 1)));
  EXPECT_LE(residual(A, B, Mat(Mat::Identity(4, 4)), Mat(Mat::Identity(1, 1)), res.P), 1e-12);
  EXPECT_LT(max_real_cl(A, B, res.K), 0.0);
}

void expect_stable_or_throw(const Mat& A, const Mat& B, const Mat& Q, const Mat& R,
                            const RiccatiOptions<double>& o, const char* label) {
  try {
    const auto res = solve_care(A, B, Q, R, o);
    const double rr = residual(A, B, Q, R, res.P);
    const double re = max_real_cl(A, B, res.K);
    std::printf("[care %s] returned: residual %.2e, max Re %.3e, iterations %d\n", label, rr, re,
                res.iterations);
    EXPECT_LT(re, 0.0);
    EXPECT_LE(res.relative_residual, o.residual_tolerance);
    EXPECT_LE(rr, 10 * o.residual_tolerance);
  } catch (const adastab::NumericalError& e) {
    std::printf("[care %s] NumericalError: %s\n", label, e.what());
  } catch (const adastab::NotWellPosedError& e) {
    std::printf("[care %s] NotWellPosedError: %s\n", label, e.what());
  }
}

TEST(Care, NearImaginaryAxisUncontrollableMode) {
  const Sys p = mechanical(10, 2, 65u);
  const int n = 12;
  Mat A = Mat::Zero(n, n), B = Mat::Zero(n, 2);
  A.topLeftCorner(10, 10) = p.A;
  A(10, 10) = -1e-8;
  A(10, 11) = 1.0;
  A(11, 10) = -1.0;
  A(11, 11) = -1e-8;
  B.topRows(10) = p.B;
  const Mat Q = Mat::Identity(n, n), R = Mat::Identity(2, 2);
  RiccatiOptions<double> o;
  expect_stable_or_throw(A, B, Q, R, o, "near imaginary axis, checked");
  o.check_assumptions = false;
  expect_stable_or_throw(A, B, Q, R, o, "near imaginary axis, unchecked");
  A(10, 10) = A(11, 11) = 0.0;  // on the axis: no stabilising solution
  EXPECT_THROW(solve_care(A, B, Q, R, o), adastab::NumericalError);
}

TEST(Care, NearlyUnstabilisablePair) {
  const Sys p = mechanical(8, 1, 67u);
  const int n = 9;
  Mat A = Mat::Zero(n, n), B = Mat::Zero(n, 1);
  A.topLeftCorner(8, 8) = p.A;
  A(8, 8) = 0.1;
  B.topRows(8) = p.B;
  const Mat Q = Mat::Identity(n, n), R = Mat::Identity(1, 1);
  RiccatiOptions<double> o;
  for (double eps : {1e-4, 1e-7, 1e-10}) {
    B(8, 0) = eps;
    o.check_assumptions = true;
    expect_stable_or_throw(A, B, Q, R, o, "nearly unstabilisable, checked");
    o.check_assumptions = false;
    expect_stable_or_throw(A, B, Q, R, o, "nearly unstabilisable, unchecked");
  }
}

TEST(Care, IterationCapAndUnreachableToleranceThrow) {
  const Sys s = mechanical(12, 1, 69u);
  RiccatiOptions<double> o;
  o.max_iterations = 1;
  // The cap bounds the doubling; under Automatic the Hamiltonian Schur
  // fallback would then solve the problem, so the cap is tested on the
  // doubling alone.
  o.method = adastab::linalg::RiccatiMethod::Doubling;
  EXPECT_THROW(solve_care(s.A, s.B, Mat(Mat::Identity(12, 12)), Mat(Mat::Identity(1, 1)), o),
               adastab::NumericalError);
  o.method = adastab::linalg::RiccatiMethod::Automatic;
  const auto r = solve_care(s.A, s.B, Mat(Mat::Identity(12, 12)), Mat(Mat::Identity(1, 1)), o);
  EXPECT_EQ(r.method, adastab::linalg::RiccatiMethod::HamiltonianSchur);
  EXPECT_NE(r.fallback_reason.find("max_iterations"), std::string::npos) << r.fallback_reason;
  RiccatiOptions<double> o2;
  o2.residual_tolerance = 1e-30;
  EXPECT_THROW(solve_care(s.A, s.B, Mat(Mat::Identity(12, 12)), Mat(Mat::Identity(1, 1)), o2),
               adastab::NumericalError);
}

// ---- preconditions ----------------------------------------------------------

struct Data {
  Mat A, B, Q, R;
};
Data good() {
  const Sys s = mechanical(4, 1, 71u);
  return {s.A, s.B, Mat::Identity(4, 4), Mat::Identity(1, 1)};
}
template <typename E>
void expect_throw_named(const Data& d, const RiccatiOptions<double>& o, const std::string& name) {
  try {
    solve_care(d.A, d.B, d.Q, d.R, o);
    ADD_FAILURE() << "no exception, expected one naming " << name;
  } catch (const E& e) {
    EXPECT_EQ(e.argument(), name) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

TEST(CarePreconditions, ANotSquare) {
  Data d = good();
  d.A = Mat::Zero(4, 3);
  expect_throw_named<adastab::DimensionError>(d, {}, "A");
}
TEST(CarePreconditions, BWrongRows) {
  Data d = good();
  d.B = Mat::Ones(5, 1);
  expect_throw_named<adastab::DimensionError>(d, {}, "B");
}
TEST(CarePreconditions, QWrongSize) {
  Data d = good();
  d.Q = Mat::Identity(2, 2);
  expect_throw_named<adastab::DimensionError>(d, {}, "Q");
}
TEST(CarePreconditions, RWrongSize) {
  Data d = good();
  d.R = Mat::Identity(3, 3);
  expect_throw_named<adastab::DimensionError>(d, {}, "R");
}
TEST(CarePreconditions, NWrongSize) {
  RiccatiOptions<double> o;
  o.N = Mat::Zero(3, 1);
  expect_throw_named<adastab::DimensionError>(good(), o, "options.N");
}
TEST(CarePreconditions, NonFinite) {
  Data d = good();
  d.A(0, 0) = std::nan("");
  expect_throw_named<adastab::InvalidArgument>(d, {}, "A");
  d = good();
  d.Q(1, 1) = INFINITY;
  expect_throw_named<adastab::InvalidArgument>(d, {}, "Q");
}
TEST(CarePreconditions, QIndefinite) {
  Data d = good();
  d.Q(0, 0) = -0.1;
  expect_throw_named<adastab::InvalidArgument>(d, {}, "Q");
}
TEST(CarePreconditions, RSingular) {
  Data d = good();
  d.R(0, 0) = 0.0;  // (a 1x1 R is singular only at 0: the test is relative)
  expect_throw_named<adastab::InvalidArgument>(d, {}, "R");
}
TEST(CarePreconditions, AlphaMustBeOne) {
  RiccatiOptions<double> o;
  o.alpha = 0.9;
  expect_throw_named<adastab::InvalidArgument>(good(), o, "options.alpha");
}
TEST(CarePreconditions, NotStabilisable) {
  Data d = good();
  Mat A = Mat::Zero(5, 5);
  A.topLeftCorner(4, 4) = d.A;
  A(4, 4) = 0.3;  // unstable, no input
  Mat B = Mat::Zero(5, 1);
  B.topRows(4) = d.B;
  d.A = A;
  d.B = B;
  d.Q = Mat::Identity(5, 5);
  expect_throw_named<adastab::NotWellPosedError>(d, {}, "(A, B)");
}
TEST(CarePreconditions, NotDetectable) {
  // Double integrator with Q weighting only the velocity: the position mode
  // (eigenvalue 0) is unobserved by Q.
  Data d;
  d.A = Mat(2, 2);
  d.A << 0, 1, 0, 0;
  d.B = Mat(2, 1);
  d.B << 0, 1;
  d.Q = Mat::Zero(2, 2);
  d.Q(1, 1) = 1.0;
  d.R = Mat::Identity(1, 1);
  expect_throw_named<adastab::NotWellPosedError>(d, {}, "(A, Q)");
}

TEST(Care, FloatSmoke) {
  using MatF = Eigen::MatrixXf;
  const Sys s = mechanical(6, 1, 73u);
  const auto res = solve_care(MatF(s.A.cast<float>()), MatF(s.B.cast<float>()),
                              MatF(MatF::Identity(6, 6)), MatF(MatF::Identity(1, 1)));
  EXPECT_TRUE(res.P.allFinite());
  const auto ref = solve_care(s.A, s.B, Mat(Mat::Identity(6, 6)), Mat(Mat::Identity(1, 1)));
  EXPECT_LE((res.P.cast<double>() - ref.P).norm(), 1e-3 * ref.P.norm());
}

TEST(Care, LongDouble) {
  const Sys s = mechanical(12, 2, 75u);
  const MatL A = s.A.cast<long double>(), B = s.B.cast<long double>();
  const auto res = solve_care(A, B, MatL(MatL::Identity(12, 12)), MatL(MatL::Identity(2, 2)));
  const long double rr = residual<MatL>(A, B, MatL::Identity(12, 12), MatL::Identity(2, 2), res.P);
  std::printf("[care long double n=12] residual %.2Le\n", rr);
  EXPECT_LE(rr, adastab::linalg::default_riccati_tolerance<long double>());
}

}  // namespace
