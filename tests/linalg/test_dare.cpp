// Tests of solve_dare (linalg/riccati.hpp) against oracles that are not the
// solver: closed forms, an independently coded residual, the Bellman
// equality, the discounted cost along trajectories (alpha shift), the
// cross-term transformation, and a reference refined in long double.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <cstdio>
#include <random>

#include "adastab/discretize/zoh.hpp"
#include "adastab/linalg/riccati.hpp"
#include "adastab/linalg/stein.hpp"
#include "support/random_systems.hpp"
#include "support/linalg_scalars.hpp"  // long double / float solvers compiled once

namespace {

using adastab::linalg::RiccatiOptions;
using adastab::linalg::solve_dare;
using Mat = Eigen::MatrixXd;
using MatL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

struct Sys {
  Mat A, B;
};

// Discrete mechanical system of n states: ZOH (h) of [[0, I], [-K, -C]] with
// floor(n/2) DOF (tests/support/random_systems.hpp) plus, for odd n, one extra
// stable first-order mode (pole -0.5, random input row).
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

// Independent residual: A'PA - P - A'PB (R + B'PB)^-1 B'PA + Q (+ N terms),
// relative as documented, with a full-pivoting LU (not the solver's code).
template <typename M>
typename M::Scalar residual(const M& A, const M& B, const M& Q, const M& R, const M& P,
                            const M& N = M()) {
  using S = typename M::Scalar;
  const M Nn = N.size() ? N : M::Zero(A.rows(), B.cols());
  const M T = B.transpose() * P * A + Nn.transpose();
  const M Mt = T.transpose() * (R + B.transpose() * P * B).fullPivLu().solve(T);
  const M AtPA = A.transpose() * P * A;
  const M Res = AtPA - P - Mt + Q;
  const S d = Q.norm() + AtPA.norm() + P.norm() + Mt.norm();
  return Res.norm() / d;
}

double spectral_radius_cl(const Mat& A, const Mat& B, const Mat& K) {
  Eigen::EigenSolver<Mat> es(A - B * K, false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

// Reference: Newton (Hewer) steps in long double from the double solution,
// the residual computed here in long double.
MatL reference_long_double(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& P0) {
  const MatL Al = A.cast<long double>(), Bl = B.cast<long double>(), Ql = Q.cast<long double>(),
             Rl = R.cast<long double>();
  MatL P = P0.cast<long double>();
  for (int s = 0; s < 3; ++s) {
    const MatL T = Bl.transpose() * P * Al;
    const MatL K = (Rl + Bl.transpose() * P * Bl).fullPivLu().solve(T);
    MatL Res = Al.transpose() * P * Al - P - T.transpose() * K + Ql;
    Res = MatL((Res + Res.transpose()) / 2.0L);
    const MatL Acl = Al - Bl * K;
    const MatL X = adastab::linalg::solve_stein(Acl, Res);
    P += X;
    P = MatL((P + P.transpose()) / 2.0L);
  }
  return P;
}

TEST(Dare, ScalarClosedForm) {
  const double a = 1.2, b = 0.5, q = 2.0, r = 3.0;
  // b^2 p^2 + (r - a^2 r - q b^2) p - q r = 0, positive root.
  const double c1 = r - a * a * r - q * b * b;
  const double p = (-c1 + std::sqrt(c1 * c1 + 4 * b * b * q * r)) / (2 * b * b);
  const auto res = solve_dare(Mat::Constant(1, 1, a), Mat::Constant(1, 1, b), Mat::Constant(1, 1, q),
                              Mat::Constant(1, 1, r));
  EXPECT_NEAR(res.P(0, 0), p, 1e-13 * p);
  EXPECT_NEAR(res.K(0, 0), b * p * a / (r + b * b * p), 1e-13);
  EXPECT_LT(std::abs(res.closed_loop_eigenvalues(0)), 1.0);
  EXPECT_LE(res.relative_residual, 1e-14);
}

TEST(Dare, ScalarAlphaShiftClosedForm) {
  const double a = 1.5, b = 0.0, q = 1.0, r = 1.0, alpha = 0.6;
  // b = 0: uncontrollable, but alpha a = 0.9 is stable: p = q / (1 - alpha^2 a^2).
  const double A0 = a;
  RiccatiOptions<double> o;
  o.alpha = alpha;
  const auto res = solve_dare(Mat::Constant(1, 1, A0), Mat::Constant(1, 1, b), Mat::Constant(1, 1, q),
                              Mat::Constant(1, 1, r), o);
  EXPECT_NEAR(res.P(0, 0), q / (1 - alpha * alpha * a * a), 1e-13);
  EXPECT_NEAR(std::abs(res.closed_loop_eigenvalues(0)), alpha * a, 1e-14);
}

TEST(Dare, ScalarCrossTermClosedForm) {
  const double a = 0.9, b = 1.0, q = 2.0, r = 1.0, nn = 0.5;
  // b^2 p^2 + ((1 - a^2) r - q b^2 + 2 a b n) p + (n^2 - q r) = 0.
  const double c1 = (1 - a * a) * r - q * b * b + 2 * a * b * nn, c0 = nn * nn - q * r;
  const double p = (-c1 + std::sqrt(c1 * c1 - 4 * b * b * c0)) / (2 * b * b);
  RiccatiOptions<double> o;
  o.N = Mat::Constant(1, 1, nn);
  const auto res = solve_dare(Mat::Constant(1, 1, a), Mat::Constant(1, 1, b), Mat::Constant(1, 1, q),
                              Mat::Constant(1, 1, r), o);
  EXPECT_NEAR(res.P(0, 0), p, 1e-13 * p);
  EXPECT_NEAR(res.K(0, 0), (a * b * p + nn) / (r + b * b * p), 1e-13);
}

class DareMechanical : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(DareMechanical, ResidualStabilityAndSymmetry) {
  const int n = GetParam().first, m = GetParam().second;
  const Sys s = discrete_mechanical(n, m, 1000u + static_cast<unsigned>(n));
  std::mt19937 rng(7u + static_cast<unsigned>(n));
  const Mat Q = Mat::Identity(n, n);
  const Mat R = adastab::test::random_spd(m, rng);
  const auto res = solve_dare(s.A, s.B, Q, R);
  const double rr = residual(s.A, s.B, Q, R, res.P);
  const double rho = spectral_radius_cl(s.A, s.B, res.K);
  std::printf("[dare n=%d m=%d] iterations %d, refinement %d, residual (solver) %.2e, (independent) "
              "%.2e, closed-loop rho %.6f\n",
              n, m, res.iterations, res.refinement_steps, res.relative_residual, rr, rho);
  EXPECT_LE(rr, 1e-11);
  EXPECT_LE(res.relative_residual, 1e-11);
  EXPECT_LT(rho, 1.0);
  EXPECT_EQ((res.P - res.P.transpose()).norm(), 0.0);
  Eigen::SelfAdjointEigenSolver<Mat> es(res.P, Eigen::EigenvaluesOnly);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);  // Q = I > 0: P > 0
  // K as documented: (R + B'PB)^-1 B'PA.
  const Mat K = (R + s.B.transpose() * res.P * s.B).ldlt().solve(s.B.transpose() * res.P * s.A);
  EXPECT_LE((K - res.K).norm(), 1e-10 * K.norm());
}

INSTANTIATE_TEST_SUITE_P(Sizes, DareMechanical,
                         ::testing::Values(std::make_pair(4, 1), std::make_pair(12, 1),
                                           std::make_pair(20, 4), std::make_pair(60, 20),
                                           std::make_pair(69, 20), std::make_pair(200, 20)));

class DareForward : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(DareForward, ForwardErrorAgainstLongDoubleReference) {
  const int n = GetParam().first, m = GetParam().second;
  const Sys s = discrete_mechanical(n, m, 2000u + static_cast<unsigned>(n));
  std::mt19937 rng(11u + static_cast<unsigned>(n));
  const Mat Q = Mat::Identity(n, n);
  const Mat R = adastab::test::random_spd(m, rng);
  const auto res = solve_dare(s.A, s.B, Q, R);
  const MatL Pref = reference_long_double(s.A, s.B, Q, R, res.P);
  const long double rref = residual<MatL>(s.A.cast<long double>(), s.B.cast<long double>(),
                                          Q.cast<long double>(), R.cast<long double>(), Pref);
  const double fe =
      static_cast<double>((res.P.cast<long double>() - Pref).norm() / Pref.norm());
  std::printf("[dare n=%d m=%d] forward error %.2e (reference residual %.2Le)\n", n, m, fe, rref);
  EXPECT_LE(rref, 1e-16L);
  EXPECT_LE(fe, 1e-10);
}

INSTANTIATE_TEST_SUITE_P(Sizes, DareForward,
                         ::testing::Values(std::make_pair(4, 1), std::make_pair(12, 1),
                                           std::make_pair(20, 4), std::make_pair(60, 20),
                                           std::make_pair(69, 20)));

TEST(Dare, BellmanEquality) {
  const Sys s = discrete_mechanical(12, 2, 5u);
  const Mat Q = Mat::Identity(12, 12), R = 0.5 * Mat::Identity(2, 2);
  const auto res = solve_dare(s.A, s.B, Q, R);
  std::mt19937 rng(3u);
  for (int t = 0; t < 5; ++t) {
    const Eigen::VectorXd x = adastab::test::random_gaussian(12, 1, rng);
    const Eigen::VectorXd u = -res.K * x;
    const Eigen::VectorXd xn = s.A * x + s.B * u;
    const double lhs = x.dot(res.P * x);
    const double rhs = x.dot(Q * x) + u.dot(R * u) + xn.dot(res.P * xn);
    EXPECT_NEAR(lhs, rhs, 1e-11 * lhs);
    // and u is the minimiser: perturbing it increases the right-hand side
    const Eigen::VectorXd up = u + 1e-3 * Eigen::VectorXd::Ones(2);
    const Eigen::VectorXd xp = s.A * x + s.B * up;
    EXPECT_GT(x.dot(Q * x) + up.dot(R * up) + xp.dot(res.P * xp), rhs);
  }
}

// Plant plus an unstable AR-type disturbance mode (|lambda| = 1.05) that the
// input cannot reach: Eq. (3.24)-like, Q = blkdiag(I, 0). Not well posed for
// alpha = 1; well posed for alpha = 0.9 (alpha * 1.05 < 1), Theorem 3.2.
Sys augmented_unstable(int nplant, int m) {
  const Sys p = discrete_mechanical(nplant, m, 77u);
  const int n = nplant + 1;
  Mat A = Mat::Zero(n, n), B = Mat::Zero(n, m);
  A.topLeftCorner(nplant, nplant) = p.A;
  A.topRightCorner(nplant, 1) = p.B.col(0);  // disturbance enters like the input
  A(nplant, nplant) = 1.05;
  B.topRows(nplant) = p.B;
  return {A, B};
}

TEST(Dare, AlphaShiftIdentityAlongTrajectories) {
  const int np = 8, m = 2, n = np + 1;
  const Sys s = augmented_unstable(np, m);
  Mat Q = Mat::Zero(n, n);
  Q.topLeftCorner(np, np).setIdentity();
  const Mat R = Mat::Identity(m, m);
  RiccatiOptions<double> o;
  o.alpha = 0.9;
  const auto res = solve_dare(s.A, s.B, Q, R, o);
  // Eq. (3.46) form of the gain.
  const double a2 = o.alpha * o.alpha;
  const Mat K346 = a2 * (R + a2 * s.B.transpose() * res.P * s.B)
                            .ldlt()
                            .solve(s.B.transpose() * res.P * s.A);
  EXPECT_LE((K346 - res.K).norm(), 1e-11 * K346.norm());
  // The shifted closed loop is stable, the original one is not (the
  // disturbance mode stays at 1.05).
  EXPECT_LT(res.closed_loop_eigenvalues.cwiseAbs().maxCoeff(), 1.0);
  EXPECT_NEAR(spectral_radius_cl(s.A, s.B, res.K), 1.05, 1e-9);
  std::mt19937 rng(9u);
  for (int t = 0; t < 3; ++t) {
    const Eigen::VectorXd x0 = adastab::test::random_gaussian(n, 1, rng);
    Eigen::VectorXd x = x0;
    double cost = 0.0, w = 1.0;
    for (int k = 0; k < 200000; ++k) {
      const Eigen::VectorXd u = -res.K * x;
      const double term = w * (x.dot(Q * x) + u.dot(R * u));
      cost += term;
      if (k > 100 && term < 1e-18 * cost) break;
      x = s.A * x + s.B * u;  // the ORIGINAL system
      w *= a2;
    }
    const double v = x0.dot(res.P * x0);
    EXPECT_NEAR(cost, v, 1e-10 * v);
  }
}

TEST(Dare, AlphaOneOnUnstableUncontrollableModeIsNotWellPosed) {
  const Sys s = augmented_unstable(8, 2);
  Mat Q = Mat::Zero(9, 9);
  Q.topLeftCorner(8, 8).setIdentity();
  EXPECT_THROW(solve_dare(s.A, s.B, Q, Mat::Identity(2, 2)), adastab::NotWellPosedError);
  // Without the check the solver must still not return a non-stabilising P.
  RiccatiOptions<double> o;
  o.check_assumptions = false;
  EXPECT_THROW(solve_dare(s.A, s.B, Q, Mat::Identity(2, 2), o), adastab::NumericalError);
}

TEST(Dare, CrossTermAgainstTransformedProblem) {
  const int n = 12, m = 3;
  const Sys s = discrete_mechanical(n, m, 31u);
  std::mt19937 rng(4u);
  const Mat R = adastab::test::random_spd(m, rng);
  const Mat N = 0.1 * adastab::test::random_gaussian(n, m, rng);
  const Mat Q = Mat::Identity(n, n) + N * R.ldlt().solve(N.transpose());  // Q - N R^-1 N' = I
  RiccatiOptions<double> o;
  o.N = N;
  const auto res = solve_dare(s.A, s.B, Q, R, o);
  EXPECT_LE(residual(s.A, s.B, Q, R, res.P, N), 1e-12);
  const Mat RiNt = R.ldlt().solve(N.transpose());
  const Mat At = s.A - s.B * RiNt;
  const auto ref = solve_dare(At, s.B, Mat(Q - N * RiNt), R);
  EXPECT_LE((res.P - ref.P).norm(), 1e-11 * ref.P.norm());
  EXPECT_LE((res.K - (ref.K + RiNt)).norm(), 1e-10 * res.K.norm());
  EXPECT_LT(spectral_radius_cl(s.A, s.B, res.K), 1.0);
}

TEST(Dare, CrossTermWithAlphaShiftEntersShiftedProblemAsGiven) {
  const int n = 6, m = 2;
  const Sys s = discrete_mechanical(n, m, 32u);
  std::mt19937 rng(5u);
  const Mat R = Mat::Identity(m, m);
  const Mat N = 0.1 * adastab::test::random_gaussian(n, m, rng);
  const Mat Q = Mat::Identity(n, n) + N * N.transpose();
  RiccatiOptions<double> o;
  o.N = N;
  o.alpha = 0.8;
  const auto res = solve_dare(s.A, s.B, Q, R, o);
  RiccatiOptions<double> o1;
  o1.N = N;
  const auto ref = solve_dare(Mat(0.8 * s.A), Mat(0.8 * s.B), Q, R, o1);
  EXPECT_LE((res.P - ref.P).norm(), 1e-12 * ref.P.norm());
  EXPECT_LE((res.K - ref.K).norm(), 1e-12 * ref.K.norm());
}

// A lightly damped discrete mode at |lambda| = 1 - 1e-8 that the input cannot
// reach, and a nearly unstabilisable pair: the solver either meets its
// residual with a stable closed loop, or throws.
void expect_stable_or_throw(const Mat& A, const Mat& B, const Mat& Q, const Mat& R,
                            const RiccatiOptions<double>& o, const char* label) {
  try {
    const auto res = solve_dare(A, B, Q, R, o);
    const double rr = residual(A, B, Q, R, res.P);
    const double rho = spectral_radius_cl(A, B, res.K);
    std::printf("[dare %s] returned: residual %.2e, rho %.12f, iterations %d\n", label, rr, rho,
                res.iterations);
    EXPECT_LT(rho, 1.0);
    EXPECT_LE(res.relative_residual, o.residual_tolerance);
    EXPECT_LE(rr, 10 * o.residual_tolerance);
    EXPECT_TRUE(res.P.allFinite());
  } catch (const adastab::NumericalError& e) {
    std::printf("[dare %s] NumericalError: %s\n", label, e.what());
  } catch (const adastab::NotWellPosedError& e) {
    std::printf("[dare %s] NotWellPosedError: %s\n", label, e.what());
  }
}

TEST(Dare, NearUnitCircleUncontrollableMode) {
  const Sys p = discrete_mechanical(10, 2, 41u);
  const int n = 12;
  Mat A = Mat::Zero(n, n), B = Mat::Zero(n, 2);
  A.topLeftCorner(10, 10) = p.A;
  const double r = 1 - 1e-8, th = 0.3;
  A(10, 10) = r * std::cos(th);
  A(10, 11) = -r * std::sin(th);
  A(11, 10) = r * std::sin(th);
  A(11, 11) = r * std::cos(th);
  B.topRows(10) = p.B;
  const Mat Q = Mat::Identity(n, n), R = Mat::Identity(2, 2);
  RiccatiOptions<double> o;
  expect_stable_or_throw(A, B, Q, R, o, "near-unit-circle, checked");
  o.check_assumptions = false;
  expect_stable_or_throw(A, B, Q, R, o, "near-unit-circle, unchecked");
  // Exactly on the unit circle and unchecked: no stabilising solution exists.
  A.bottomRightCorner(2, 2) /= r;
  EXPECT_THROW(solve_dare(A, B, Q, R, o), adastab::NumericalError);
}

TEST(Dare, NearlyUnstabilisablePair) {
  const Sys p = discrete_mechanical(8, 1, 43u);
  const int n = 9;
  Mat A = Mat::Zero(n, n), B = Mat::Zero(n, 1);
  A.topLeftCorner(8, 8) = p.A;
  A(8, 8) = 1.01;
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

TEST(Dare, IllConditionedWeights) {
  const Sys s = discrete_mechanical(20, 4, 45u);
  Mat Q = Mat::Identity(20, 20);
  Q(0, 0) = 1e8;
  Q(1, 1) = 1e-8;
  const Mat R = 1e-6 * Mat::Identity(4, 4);
  expect_stable_or_throw(s.A, s.B, Q, R, RiccatiOptions<double>(), "ill-conditioned weights");
}

TEST(Dare, RigidBodyModeAndSingularA) {
  // Double integrator sampled (eigenvalue 1, Jordan block) plus a pure delay
  // state (A singular).
  const double h = 0.1;
  Mat A(3, 3);
  A << 1, h, 0, 0, 1, 0, 0, 0, 0;
  Mat B(3, 1);
  B << h * h / 2, h, 1;
  const auto res = solve_dare(A, B, Mat::Identity(3, 3), Mat::Identity(1, 1));
  EXPECT_LE(residual(A, B, Mat(Mat::Identity(3, 3)), Mat(Mat::Identity(1, 1)), res.P), 1e-13);
  EXPECT_LT(spectral_radius_cl(A, B, res.K), 1.0);
}

TEST(Dare, UnreachableToleranceAndIterationCapThrowNumericalError) {
  const Sys s = discrete_mechanical(12, 1, 47u);
  const Mat Q = Mat::Identity(12, 12), R = Mat::Identity(1, 1);
  RiccatiOptions<double> o;
  o.residual_tolerance = 1e-30;
  try {
    solve_dare(s.A, s.B, Q, R, o);
    ADD_FAILURE() << "expected NumericalError";
  } catch (const adastab::NumericalError& e) {
    EXPECT_GT(e.residual(), 0.0);
    EXPECT_NE(std::string(e.what()).find("relative residual"), std::string::npos);
  }
  RiccatiOptions<double> o2;
  o2.max_iterations = 1;
  EXPECT_THROW(solve_dare(s.A, s.B, Q, R, o2), adastab::NumericalError);
}

TEST(Dare, AlwaysRefineTakesANewtonStep) {
  const Sys s = discrete_mechanical(12, 2, 49u);
  RiccatiOptions<double> o;
  o.always_refine = true;
  const auto res = solve_dare(s.A, s.B, Mat(Mat::Identity(12, 12)), Mat(Mat::Identity(2, 2)), o);
  EXPECT_LE(res.relative_residual, 1e-11);
  EXPECT_LE(res.refinement_steps, o.max_refinement_steps);
}

// Issue 13, item 1: a lightly damped mode in mixed units (one state scaled by
// 2^27, ||A|| ~ 1.3e6). The Stein singularity test rejected the closed loop's
// Newton step, and solve_dare swallowed the throw, so always_refine silently
// did nothing. The closed loop is stable, so the Stein equation of the Newton
// step is well posed and must be solvable.
TEST(Dare, IllScaledNewtonRefinementRuns) {
  Mat Dm(2, 2);
  Dm << 0, 1, -4, -1e-3;
  Mat Bc(2, 1);
  Bc << 0, 1;
  const auto d = adastab::discretize::zoh(Dm, Bc, 0.01);
  const double s = std::ldexp(1.0, 27);
  Mat A = d.Ad, B = d.Bd;
  A(0, 1) *= s;
  A(1, 0) /= s;
  B(0, 0) /= s;  // S^-1 (Ad, Bd) S with S = diag(s, 1)
  // Expensive control (R = 1e15 in these units) leaves the closed-loop pair
  // at |lambda| = 0.9905, where the old test's tolerance (0.04 at this norm)
  // exceeded |1 - lambda mu| = 0.019.
  const Mat Q = Mat::Identity(2, 2), R = 1e15 * Mat::Identity(1, 1);
  RiccatiOptions<double> o;
  o.always_refine = true;
  const auto res = solve_dare(A, B, Q, R, o);
  EXPECT_LE(residual(A, B, Q, R, res.P), 1e-12);
  EXPECT_GT(spectral_radius_cl(A, B, res.K), 0.98);  // the regime of the defect
  EXPECT_GE(res.refinement_steps, 1);  // the forced Newton step was taken and lowered the residual
  const Mat Acl = A - B * res.K;
  EXPECT_NO_THROW(adastab::linalg::solve_stein(Acl, Mat(Mat::Identity(2, 2))));
  EXPECT_FALSE(res.refinement_failed) << res.refinement_failure;
}

// A mode 2^-50 inside the unit circle that B cannot reach (assumption checks
// off): the closed loop's Stein equation is numerically singular
// (|1 - lambda^2| = 1.8e-15 is below what the Schur form of A can resolve),
// so the Newton step cannot be computed. solve_dare used to swallow that;
// now the result says so, and the returned P still passes the acceptance
// tests (stabilising, residual within tolerance).
TEST(Dare, FailedNewtonStepIsReported) {
  Mat A = Mat::Zero(2, 2);
  A(0, 0) = 1.0 - std::ldexp(1.0, -50);
  A(1, 1) = 0.5;
  Mat B(2, 1);
  B << 0, 1;
  const Mat Q = Mat::Identity(2, 2), R = Mat::Identity(1, 1);
  RiccatiOptions<double> o;
  o.check_assumptions = false;
  o.always_refine = true;
  // The uncontrollable mode a = 1 - 2^-50 makes the problem as ill-conditioned
  // as double allows: P11 = 1 / (1 - a^2), whose relative sensitivity to a
  // relative perturbation eps of a is 2 a^2 / (1 - a^2) eps ~ 0.25. By default
  // the solver says so and throws; this test is about the Newton report, so
  // the conditioning check is switched off.
  EXPECT_THROW(solve_dare(A, B, Q, R, o), adastab::NumericalError);
  o.max_forward_error = std::numeric_limits<double>::infinity();
  const auto res = solve_dare(A, B, Q, R, o);
  EXPECT_TRUE(res.refinement_failed);
  EXPECT_EQ(res.refinement_steps, 0);
  EXPECT_NE(res.refinement_failure.find("product ~1"), std::string::npos) << res.refinement_failure;
  EXPECT_LT(spectral_radius_cl(A, B, res.K), 1.0);
  EXPECT_LE(res.relative_residual, o.residual_tolerance);
  const double a = A(0, 0), eps = std::numeric_limits<double>::epsilon();
  const double sensitivity = 2 * a * a / (1 - a * a) * eps;
  EXPECT_GT(res.forward_error_estimate, 0.5 * sensitivity);
  EXPECT_LT(res.forward_error_estimate, 2.0 * sensitivity);
}

// The estimate against a closed form: with an uncontrollable mode a (B = 0 in
// its row), that mode's block of the DARE is the Stein equation
// a^2 p - p + 1 = 0, p = 1 / (1 - a^2), whose relative sensitivity is
// 2 a^2 / (1 - a^2) eps. The estimate must track it as a -> 1, and the
// default bound (1e-6) decide between returning and throwing.
TEST(Dare, ForwardErrorEstimateFollowsTheClosedFormSensitivity) {
  const double eps = std::numeric_limits<double>::epsilon();
  for (int k : {4, 10, 20, 28, 36}) {
    Mat A = Mat::Zero(2, 2);
    A(0, 0) = 1.0 - std::ldexp(1.0, -k);
    A(1, 1) = 0.5;
    Mat B(2, 1);
    B << 0, 1;
    const Mat Q = Mat::Identity(2, 2), R = Mat::Identity(1, 1);
    RiccatiOptions<double> o;
    o.check_assumptions = false;  // the PBH margin would reject the last cases first
    o.max_forward_error = std::numeric_limits<double>::infinity();
    const auto res = solve_dare(A, B, Q, R, o);
    const double a = A(0, 0);
    const double sensitivity = 2 * a * a / (1 - a * a) * eps;
    EXPECT_GT(res.forward_error_estimate, 0.3 * sensitivity) << k;
    EXPECT_LT(res.forward_error_estimate, 3.0 * sensitivity) << k;
    // With the default bound it is returned exactly when the estimate is below 1e-6.
    RiccatiOptions<double> d;
    d.check_assumptions = false;
    if (res.forward_error_estimate <= 1e-6) {
      EXPECT_NO_THROW(solve_dare(A, B, Q, R, d)) << k;
    } else {
      EXPECT_THROW(solve_dare(A, B, Q, R, d), adastab::NumericalError) << k;
    }
  }
}

// ---- preconditions: one test each -------------------------------------------

struct Data {
  Mat A, B, Q, R;
};
Data good() {
  const Sys s = discrete_mechanical(4, 1, 51u);
  return {s.A, s.B, Mat::Identity(4, 4), Mat::Identity(1, 1)};
}

template <typename E>
void expect_throw_named(const Data& d, const RiccatiOptions<double>& o, const std::string& name) {
  try {
    solve_dare(d.A, d.B, d.Q, d.R, o);
    ADD_FAILURE() << "no exception, expected one naming " << name;
  } catch (const E& e) {
    EXPECT_EQ(e.argument(), name) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

TEST(DarePreconditions, ANotSquare) {
  Data d = good();
  d.A = Mat::Zero(4, 3);
  expect_throw_named<adastab::DimensionError>(d, {}, "A");
}
TEST(DarePreconditions, AEmpty) {
  Data d = good();
  d.A = Mat(0, 0);
  expect_throw_named<adastab::DimensionError>(d, {}, "A");
}
TEST(DarePreconditions, BWrongRows) {
  Data d = good();
  d.B = Mat::Ones(3, 1);
  expect_throw_named<adastab::DimensionError>(d, {}, "B");
}
TEST(DarePreconditions, BNoColumns) {
  Data d = good();
  d.B = Mat(4, 0);
  expect_throw_named<adastab::DimensionError>(d, {}, "B");
}
TEST(DarePreconditions, QWrongSize) {
  Data d = good();
  d.Q = Mat::Identity(3, 3);
  expect_throw_named<adastab::DimensionError>(d, {}, "Q");
}
TEST(DarePreconditions, RWrongSize) {
  Data d = good();
  d.R = Mat::Identity(2, 2);
  expect_throw_named<adastab::DimensionError>(d, {}, "R");
}
TEST(DarePreconditions, NWrongSize) {
  RiccatiOptions<double> o;
  o.N = Mat::Zero(4, 2);
  expect_throw_named<adastab::DimensionError>(good(), o, "options.N");
}
TEST(DarePreconditions, NonFiniteA) {
  Data d = good();
  d.A(1, 2) = std::nan("");
  expect_throw_named<adastab::InvalidArgument>(d, {}, "A");
}
TEST(DarePreconditions, NonFiniteB) {
  Data d = good();
  d.B(0, 0) = INFINITY;
  expect_throw_named<adastab::InvalidArgument>(d, {}, "B");
}
TEST(DarePreconditions, NonFiniteQ) {
  Data d = good();
  d.Q(0, 0) = std::nan("");
  expect_throw_named<adastab::InvalidArgument>(d, {}, "Q");
}
TEST(DarePreconditions, NonFiniteR) {
  Data d = good();
  d.R(0, 0) = INFINITY;
  expect_throw_named<adastab::InvalidArgument>(d, {}, "R");
}
TEST(DarePreconditions, NonFiniteN) {
  RiccatiOptions<double> o;
  o.N = Mat::Zero(4, 1);
  o.N(2, 0) = std::nan("");
  expect_throw_named<adastab::InvalidArgument>(good(), o, "options.N");
}
TEST(DarePreconditions, QNotSymmetric) {
  Data d = good();
  d.Q(0, 1) = 0.5;
  expect_throw_named<adastab::InvalidArgument>(d, {}, "Q");
}
TEST(DarePreconditions, QIndefinite) {
  Data d = good();
  d.Q(3, 3) = -1e-3;
  expect_throw_named<adastab::InvalidArgument>(d, {}, "Q");
}
TEST(DarePreconditions, QTinyNegativeEigenvalueAccepted) {
  Data d = good();
  d.Q(3, 3) = -1e-14;  // roundoff-sized relative to ||Q|| = 1
  EXPECT_NO_THROW(solve_dare(d.A, d.B, d.Q, d.R));
}
TEST(DarePreconditions, RSingular) {
  Data d = good();
  d.R(0, 0) = 0.0;
  expect_throw_named<adastab::InvalidArgument>(d, {}, "R");
}
TEST(DarePreconditions, RIndefinite) {
  Data d = good();
  d.R(0, 0) = -1.0;
  expect_throw_named<adastab::InvalidArgument>(d, {}, "R");
}
TEST(DarePreconditions, NMakesCostIndefinite) {
  RiccatiOptions<double> o;
  o.N = Mat::Zero(4, 1);
  o.N(0, 0) = 2.0;  // Q - N R^-1 N' has -3 on the diagonal
  expect_throw_named<adastab::InvalidArgument>(good(), o, "options.N");
}
TEST(DarePreconditions, AlphaZero) {
  RiccatiOptions<double> o;
  o.alpha = 0.0;
  expect_throw_named<adastab::InvalidArgument>(good(), o, "options.alpha");
}
TEST(DarePreconditions, AlphaAboveOne) {
  RiccatiOptions<double> o;
  o.alpha = 1.0 + 1e-12;
  expect_throw_named<adastab::InvalidArgument>(good(), o, "options.alpha");
}
TEST(DarePreconditions, AlphaNaN) {
  RiccatiOptions<double> o;
  o.alpha = std::nan("");
  expect_throw_named<adastab::InvalidArgument>(good(), o, "options.alpha");
}
TEST(DarePreconditions, ToleranceNotPositive) {
  RiccatiOptions<double> o;
  o.residual_tolerance = 0.0;
  expect_throw_named<adastab::InvalidArgument>(good(), o, "options.residual_tolerance");
}
TEST(DarePreconditions, MaxIterationsZero) {
  RiccatiOptions<double> o;
  o.max_iterations = 0;
  expect_throw_named<adastab::InvalidArgument>(good(), o, "options.max_iterations");
}
TEST(DarePreconditions, MaxRefinementNegative) {
  RiccatiOptions<double> o;
  o.max_refinement_steps = -1;
  expect_throw_named<adastab::InvalidArgument>(good(), o, "options.max_refinement_steps");
}
TEST(DarePreconditions, NotStabilisable) {
  Data d = good();
  Mat A = Mat::Zero(5, 5);
  A.topLeftCorner(4, 4) = d.A;
  A(4, 4) = 1.2;  // unstable, no input
  Mat B = Mat::Zero(5, 1);
  B.topRows(4) = d.B;
  d.A = A;
  d.B = B;
  d.Q = Mat::Identity(5, 5);
  expect_throw_named<adastab::NotWellPosedError>(d, {}, "(A, B)");
}
TEST(DarePreconditions, NotDetectable) {
  // A = diag(0.5, 1), B = [1; 1] is controllable; Q sees only state 1, so the
  // marginal mode (eigenvalue 1) of state 2 is not detectable.
  Data d;
  d.A = Mat::Zero(2, 2);
  d.A(0, 0) = 0.5;
  d.A(1, 1) = 1.0;
  d.B = Mat::Ones(2, 1);
  d.Q = Mat::Zero(2, 2);
  d.Q(0, 0) = 1.0;
  d.R = Mat::Identity(1, 1);
  expect_throw_named<adastab::NotWellPosedError>(d, {}, "(A, Q)");
}
TEST(DarePreconditions, ShiftedPairChecked) {
  // (A, B) not stabilisable at alpha = 1 (mode 1.2 unreachable), but alpha A
  // is stable for alpha = 0.8: accepted; for alpha = 0.9 (0.9 * 1.2 > 1) not.
  Data d = good();
  Mat A = Mat::Zero(5, 5);
  A.topLeftCorner(4, 4) = d.A;
  A(4, 4) = 1.2;
  Mat B = Mat::Zero(5, 1);
  B.topRows(4) = d.B;
  d.A = A;
  d.B = B;
  d.Q = Mat::Identity(5, 5);
  RiccatiOptions<double> o;
  o.alpha = 0.8;
  EXPECT_NO_THROW(solve_dare(d.A, d.B, d.Q, d.R, o));
  o.alpha = 0.9;
  expect_throw_named<adastab::NotWellPosedError>(d, o, "(A, B)");
}

// ---- other scalar types -----------------------------------------------------

TEST(Dare, FloatSmoke) {
  using MatF = Eigen::MatrixXf;
  const Sys s = discrete_mechanical(6, 1, 53u);
  const MatF A = s.A.cast<float>(), B = s.B.cast<float>();
  const auto res = solve_dare(A, B, MatF(MatF::Identity(6, 6)), MatF(MatF::Identity(1, 1)));
  EXPECT_TRUE(res.P.allFinite());
  EXPECT_LE(res.relative_residual, adastab::linalg::default_riccati_tolerance<float>());
  const auto ref = solve_dare(s.A, s.B, Mat(Mat::Identity(6, 6)), Mat(Mat::Identity(1, 1)));
  EXPECT_LE((res.P.cast<double>() - ref.P).norm(), 1e-3 * ref.P.norm());
}

TEST(Dare, LongDouble) {
  const Sys s = discrete_mechanical(12, 2, 55u);
  const MatL A = s.A.cast<long double>(), B = s.B.cast<long double>();
  const auto res = solve_dare(A, B, MatL(MatL::Identity(12, 12)), MatL(MatL::Identity(2, 2)));
  const long double rr = residual<MatL>(A, B, MatL::Identity(12, 12), MatL::Identity(2, 2), res.P);
  std::printf("[dare long double n=12] residual %.2Le (tolerance %.2Le)\n", rr,
              adastab::linalg::default_riccati_tolerance<long double>());
  EXPECT_LE(rr, adastab::linalg::default_riccati_tolerance<long double>());
}

}  // namespace
