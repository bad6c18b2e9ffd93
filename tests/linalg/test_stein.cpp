// Tests for solve_stein: A' X A - X + Q = 0.
// Oracles: the dense Kronecker-product solve, closed forms, the residual.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "adastab/linalg/stein.hpp"
#include "support/random_systems.hpp"
#include "support/linalg_scalars.hpp"  // long double / float solvers compiled once

namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using adastab::linalg::RealSchurFactor;
using adastab::linalg::solve_stein;
using adastab::test::mechanical_system;
using adastab::test::random_gaussian;
using adastab::test::random_spd;

template <typename S>
using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;

MatrixXd kron(const MatrixXd& a, const MatrixXd& b) {
  MatrixXd k(a.rows() * b.rows(), a.cols() * b.cols());
  for (Index i = 0; i < a.rows(); ++i)
    for (Index j = 0; j < a.cols(); ++j) k.block(i * b.rows(), j * b.cols(), b.rows(), b.cols()) = a(i, j) * b;
  return k;
}

// vec(A' X A) = (A' (x) A') vec X, so (I - A' (x) A') vec X = vec Q
MatrixXd kron_stein(const MatrixXd& A, const MatrixXd& Q) {
  const Index n = A.rows();
  const MatrixXd K = MatrixXd::Identity(n * n, n * n) - kron(A.transpose(), A.transpose());
  const Eigen::VectorXd x = K.fullPivLu().solve(Q.reshaped());
  return x.reshaped(n, n);
}

template <typename S>
S residual(const Mat<S>& A, const Mat<S>& Q, const Mat<S>& X) {
  return (A.transpose() * X * A - X + Q).norm() / (A.norm() * A.norm() * X.norm() + X.norm() + Q.norm());
}

MatrixXd random_symmetric(Index n, std::mt19937& rng) {
  const MatrixXd g = random_gaussian(n, n, rng);
  return g + g.transpose();
}

MatrixXd discrete_mechanical(Index dof, double h, std::mt19937& rng) {
  const auto sys = mechanical_system(dof, 1, rng);
  return MatrixXd((h * sys.A).exp());
}

TEST(Stein, MatchesKroneckerOnSmallCases) {
  std::mt19937 rng(401);
  for (Index n = 1; n <= 8; ++n) {
    for (int kind = 0; kind < 3; ++kind) {
      MatrixXd A;
      if (kind == 0) {  // contractive
        A = 0.7 / (std::sqrt(double(n)) + 1.0) * random_gaussian(n, n, rng);
      } else if (kind == 1) {  // expansive but regular: all |lambda| > 1
        A = 3.0 * MatrixXd::Identity(n, n) + 0.5 / (std::sqrt(double(n)) + 1.0) * random_gaussian(n, n, rng);
      } else {  // non-normal with complex pairs, spectral radius 0.8
        MatrixXd t = 2.0 * MatrixXd(random_gaussian(n, n, rng).triangularView<Eigen::StrictlyUpper>());
        for (Index i = 0; i + 1 < n; i += 2) {
          t(i, i) = t(i + 1, i + 1) = 0.4;
          t(i, i + 1) = 0.6;
          t(i + 1, i) = -0.8;  // eigenvalues 0.4 +- 0.69i
        }
        if (n % 2) t(n - 1, n - 1) = -0.5;
        const MatrixXd q = Eigen::HouseholderQR<MatrixXd>(random_gaussian(n, n, rng)).householderQ();
        A = q * t * q.transpose();
      }
      const MatrixXd Q = random_symmetric(n, rng);
      const MatrixXd X = solve_stein(A, Q);
      const MatrixXd Xk = kron_stein(A, Q);
      EXPECT_LE((X - Xk).norm(), 1e-10 * Xk.norm()) << "n=" << n << " kind=" << kind;
    }
  }
  for (Index dof = 1; dof <= 4; ++dof) {
    const MatrixXd A = discrete_mechanical(dof, 0.1, rng);
    const MatrixXd Q = MatrixXd::Identity(2 * dof, 2 * dof);
    const MatrixXd Xk = kron_stein(A, Q);
    EXPECT_LE((solve_stein(A, Q) - Xk).norm(), 1e-10 * Xk.norm()) << "dof=" << dof;
  }
}

TEST(Stein, ScalarClosedForm) {
  MatrixXd a(1, 1), q(1, 1);
  a << 0.5;
  q << 3.0;
  EXPECT_NEAR(solve_stein(a, q)(0, 0), 4.0, 1e-15);  // x = q / (1 - a^2)
  a << -2.0;
  EXPECT_NEAR(solve_stein(a, q)(0, 0), -1.0, 1e-15);
}

TEST(Stein, RotatedDiagonalClosedForm) {
  // A = V D V': X = V Xd V', (Xd)_ij = (V' Q V)_ij / (1 - d_i d_j).
  std::mt19937 rng(402);
  const Index n = 6;
  Eigen::VectorXd d(n);
  d << 0.9, -0.5, 0.1, 0.99, -0.7, 0.3;
  const MatrixXd V = Eigen::HouseholderQR<MatrixXd>(random_gaussian(n, n, rng)).householderQ();
  const MatrixXd A = V * d.asDiagonal() * V.transpose();
  const MatrixXd Q = random_symmetric(n, rng);
  const MatrixXd Qd = V.transpose() * Q * V;
  MatrixXd Xd(n, n);
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j) Xd(i, j) = Qd(i, j) / (1.0 - d(i) * d(j));
  const MatrixXd Xref = V * Xd * V.transpose();
  EXPECT_LE((solve_stein(A, Q) - Xref).norm(), 1e-13 * Xref.norm());
}

TEST(Stein, DiscretisedMechanicalSystemsUpTo200) {
  std::mt19937 rng(403);
  for (Index dof : {1, 6, 20, 35, 100}) {
    const Index n = 2 * dof;
    const MatrixXd A = discrete_mechanical(dof, 0.05, rng);
    const MatrixXd Q = MatrixXd::Identity(n, n);
    const MatrixXd X = solve_stein(A, Q);
    EXPECT_LE(residual<double>(A, Q, X), 1e-13) << "n=" << n;
    EXPECT_EQ((X - X.transpose()).norm(), 0.0);
    EXPECT_EQ(Eigen::LLT<MatrixXd>(X).info(), Eigen::Success) << "n=" << n;
    const MatrixXd Qs = random_spd(n, rng);
    EXPECT_LE(residual<double>(A, Qs, solve_stein(A, Qs)), 1e-13) << "n=" << n;
  }
}

TEST(Stein, ReusedFactorGivesFreshAnswer) {
  std::mt19937 rng(404);
  const MatrixXd A = discrete_mechanical(15, 0.1, rng);
  const RealSchurFactor<double> f(A);
  for (int k = 0; k < 4; ++k) {
    const MatrixXd Q = random_symmetric(30, rng);
    const MatrixXd X = solve_stein(A, Q);
    EXPECT_LE((solve_stein(f, Q) - X).norm(), 1e-14 * X.norm());
  }
}

TEST(Stein, LongDoubleAgreesWithDouble) {
  using LD = long double;
  std::mt19937 rng(405);
  const MatrixXd A = discrete_mechanical(5, 0.1, rng);
  const MatrixXd Q = random_spd(10, rng);
  const Mat<LD> Al = A.cast<LD>(), Ql = Q.cast<LD>();
  const Mat<LD> Xl = solve_stein(Al, Ql);
  EXPECT_LE(residual<LD>(Al, Ql, Xl), 1e-16L);
  const MatrixXd X = solve_stein(A, Q);
  EXPECT_LE((Xl.cast<double>() - X).norm(), 1e-11 * X.norm());
  const RealSchurFactor<LD> fl(Al);
  EXPECT_LE((solve_stein(fl, Ql) - Xl).norm(), 1e-17L * Xl.norm());
}

TEST(Stein, FloatSmoke) {
  std::mt19937 rng(406);
  const Mat<float> A = discrete_mechanical(3, 0.2, rng).cast<float>();
  const Mat<float> Q = Mat<float>::Identity(6, 6);
  const Mat<float> X = solve_stein(A, Q);
  EXPECT_LE(residual<float>(A, Q, X), 1e-5f);
}

template <typename F>
void expect_argument(F&& f, const std::string& name) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one naming " << name;
  } catch (const adastab::InvalidArgument& e) {
    EXPECT_EQ(e.argument(), name) << e.what();
  }
}

TEST(Stein, PreconditionsThrowDocumentedTypes) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const MatrixXd A = 0.5 * MatrixXd::Identity(3, 3), Q = MatrixXd::Identity(3, 3);
  MatrixXd An = A, Qn = Q, Qa = Q;
  An(2, 1) = nan;
  Qn(1, 1) = nan;
  Qa(2, 0) = 1.0;  // not symmetric
  expect_argument([&] { solve_stein(An, Q); }, "A");
  expect_argument([&] { solve_stein(A, Qn); }, "Q");
  expect_argument([&] { solve_stein(A, Qa); }, "Q");
  EXPECT_THROW(solve_stein(MatrixXd::Ones(2, 3), Q), adastab::DimensionError);
  EXPECT_THROW(solve_stein(A, MatrixXd::Identity(4, 4)), adastab::DimensionError);
  EXPECT_THROW(solve_stein(MatrixXd(0, 0), MatrixXd(0, 0)), adastab::DimensionError);
  const RealSchurFactor<double> f(A);
  EXPECT_THROW(solve_stein(f, Qn), adastab::InvalidArgument);
  EXPECT_THROW(solve_stein(f, Qa), adastab::InvalidArgument);
  EXPECT_THROW(solve_stein(f, MatrixXd::Identity(2, 2)), adastab::DimensionError);
}

TEST(Stein, UnitCircleEigenvaluesThrowNotWellPosed) {
  MatrixXd R(2, 2);
  R << std::cos(0.7), std::sin(0.7), -std::sin(0.7), std::cos(0.7);  // e^{+-0.7i}
  try {
    solve_stein(R, MatrixXd::Identity(2, 2));
    FAIL();
  } catch (const adastab::NotWellPosedError& e) {
    EXPECT_EQ(e.argument(), "A");
    EXPECT_NE(std::string(e.what()).find("A' X A - X + Q = 0"), std::string::npos) << e.what();
  }
  MatrixXd one(1, 1);
  one << -1.0;
  EXPECT_THROW(solve_stein(one, MatrixXd::Identity(1, 1)), adastab::NotWellPosedError);
  MatrixXd D = MatrixXd::Zero(2, 2);
  D.diagonal() << 0.5, 2.0;  // reciprocal pair
  EXPECT_THROW(solve_stein(D, MatrixXd::Identity(2, 2)), adastab::NotWellPosedError);
  // Undamped oscillator discretised exactly: |lambda| = 1.
  MatrixXd U(2, 2);
  U << 0, 1, -4, 0;
  const MatrixXd Ud = (0.1 * U).exp();
  EXPECT_THROW(solve_stein(RealSchurFactor<double>(Ud), MatrixXd::Identity(2, 2)), adastab::NotWellPosedError);
  // A lightly damped one is accepted.
  MatrixXd Dm(2, 2);
  Dm << 0, 1, -4, -1e-3;
  const MatrixXd Dd = (0.1 * Dm).exp();
  EXPECT_NO_THROW(solve_stein(Dd, MatrixXd::Identity(2, 2)));
}

// Long-double Kronecker solve of A' X A - X + Q = 0 for a well-scaled A
// (the Kronecker matrix of an ill-scaled one is too ill-conditioned even in
// long double, so the ill-scaled cases below reduce to this one exactly).
MatrixXd kron_stein_long(const MatrixXd& A, const MatrixXd& Q) {
  using ML = Mat<long double>;
  const Index n = A.rows();
  const ML Al = A.cast<long double>();
  ML K = ML::Identity(n * n, n * n);
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j) K.block(i * n, j * n, n, n) -= Al(j, i) * Al.transpose();
  const Eigen::Matrix<long double, Eigen::Dynamic, 1> q = Q.cast<long double>().reshaped();
  const Eigen::Matrix<long double, Eigen::Dynamic, 1> x = K.fullPivLu().solve(q);
  return x.reshaped(n, n).cast<double>();
}

// Issue 13, item 1: the singularity test compared |1 - lambda mu| with
// 100 eps (1 + ||A||_F^2), which for ||A|| = 1e7 is 2.2, so this well-posed
// problem (|1 - lambda_i lambda_j| >= 0.75) was rejected.
TEST(Stein, IllScaledWellPosedTriangularIsSolved) {
  MatrixXd A(2, 2);
  A << 0.5, 1e7, 0, 0.4;
  const MatrixXd Q = MatrixXd::Identity(2, 2);
  MatrixXd X;
  ASSERT_NO_THROW(X = solve_stein(A, Q));
  // Closed form for upper triangular A = [[a, b], [0, d]], in long double.
  const long double a = 0.5L, b = 1e7L, d = 0.4L;
  const long double x11 = 1.0L / (1.0L - a * a);
  const long double x12 = (a * b * x11) / (1.0L - a * d);
  const long double x22 = (1.0L + b * b * x11 + 2.0L * b * d * x12) / (1.0L - d * d);
  MatrixXd ref(2, 2);
  ref << double(x11), double(x12), double(x12), double(x22);
  EXPECT_LE((X - ref).norm() / ref.norm(), 1e-14);
  EXPECT_LE(std::abs(X(0, 0) - ref(0, 0)) / ref(0, 0), 1e-14);  // the small entry too
  EXPECT_LE(residual<double>(A, Q, X), 1e-15);
}

// A lightly damped mode (|lambda| = 0.99995) in mixed units (a state scaled
// by 2^17, so ||A|| ~ 1e5): the old test rejected every |lambda| > 0.9999 at
// this norm.
TEST(Stein, MixedUnitsLightlyDampedModeIsSolved) {
  MatrixXd Dm(2, 2);
  Dm << 0, 1, -4, -1e-3;
  const MatrixXd Dd = (0.1 * Dm).exp();
  const double s = std::ldexp(1.0, 17);
  MatrixXd A = Dd;
  A(0, 1) *= s;
  A(1, 0) /= s;  // S^-1 Dd S with S = diag(s, 1): an exact similarity
  const MatrixXd Q = MatrixXd::Identity(2, 2);
  MatrixXd X;
  ASSERT_NO_THROW(X = solve_stein(A, Q));
  // With D = diag(1, s), A = D^-1 Dd D, so X = D Y D where Y solves the
  // well-scaled equation of Dd with right-hand side D^-1 Q D^-1.
  const Eigen::Vector2d dd(1.0, s);
  const MatrixXd Y = kron_stein_long(Dd, MatrixXd(dd.cwiseInverse().asDiagonal() * Q * dd.cwiseInverse().asDiagonal()));
  const MatrixXd ref = dd.asDiagonal() * Y * dd.asDiagonal();
  for (Index i = 0; i < 2; ++i)
    for (Index j = 0; j < 2; ++j) EXPECT_LE(std::abs(X(i, j) - ref(i, j)), 1e-9 * std::abs(ref(i, j))) << i << j;
  EXPECT_LE(residual<double>(A, Q, X), 1e-14);
}

// The rescaled test must still reject exact singularity at any scale.
TEST(Stein, IllScaledSingularStillThrows) {
  MatrixXd A(2, 2);
  A << 1.0, 1e7, 0, 0.4;  // eigenvalue 1: lambda^2 = 1
  EXPECT_THROW(solve_stein(A, MatrixXd::Identity(2, 2)), adastab::NotWellPosedError);
  MatrixXd B(2, 2);
  B << 0.5, 1e7, 0, 2.0;  // reciprocal pair 0.5 * 2 = 1
  EXPECT_THROW(solve_stein(B, MatrixXd::Identity(2, 2)), adastab::NotWellPosedError);
  const double s = std::ldexp(1.0, 17);
  MatrixXd R(2, 2);
  R << std::cos(0.7), std::sin(0.7) * s, -std::sin(0.7) / s, std::cos(0.7);  // e^{+-0.7i}, ||R|| ~ 1e5
  EXPECT_THROW(solve_stein(R, MatrixXd::Identity(2, 2)), adastab::NotWellPosedError);
}

}  // namespace
