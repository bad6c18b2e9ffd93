// Tests for solve_lyapunov: A' X + X A + Q = 0.
// Oracles: the dense Kronecker-product solve, closed forms, the residual.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "adastab/linalg/lyapunov.hpp"
#include "support/random_systems.hpp"
#include "support/linalg_scalars.hpp"  // long double / float solvers compiled once

namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using adastab::linalg::RealSchurFactor;
using adastab::linalg::solve_lyapunov;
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

// vec(A' X + X A) = (I (x) A' + A' (x) I) vec X = -vec Q
MatrixXd kron_lyapunov(const MatrixXd& A, const MatrixXd& Q) {
  const Index n = A.rows();
  const MatrixXd I = MatrixXd::Identity(n, n);
  const MatrixXd K = kron(I, A.transpose()) + kron(A.transpose(), I);
  const Eigen::VectorXd x = K.fullPivLu().solve(-Q.reshaped());
  return x.reshaped(n, n);
}

template <typename S>
S residual(const Mat<S>& A, const Mat<S>& Q, const Mat<S>& X) {
  return (A.transpose() * X + X * A + Q).norm() / (S(2) * A.norm() * X.norm() + Q.norm());
}

MatrixXd random_symmetric(Index n, std::mt19937& rng) {
  const MatrixXd g = random_gaussian(n, n, rng);
  return g + g.transpose();
}

TEST(Lyapunov, MatchesKroneckerOnSmallCases) {
  std::mt19937 rng(301);
  for (Index n = 1; n <= 8; ++n) {
    for (int kind = 0; kind < 3; ++kind) {
      MatrixXd A;
      if (kind == 0) {
        A = random_gaussian(n, n, rng) - (2.0 * std::sqrt(double(n)) + 1.0) * MatrixXd::Identity(n, n);
      } else if (kind == 1) {  // unstable but regular: all Re lambda > 0
        A = random_gaussian(n, n, rng) + (2.0 * std::sqrt(double(n)) + 1.0) * MatrixXd::Identity(n, n);
      } else {  // non-normal with complex pairs
        MatrixXd t = 10.0 * MatrixXd(random_gaussian(n, n, rng).triangularView<Eigen::StrictlyUpper>());
        for (Index i = 0; i + 1 < n; i += 2) {
          t(i, i) = t(i + 1, i + 1) = -1.0;
          t(i, i + 1) = 2.0;
          t(i + 1, i) = -3.0;
        }
        if (n % 2) t(n - 1, n - 1) = -0.5;
        const MatrixXd q = Eigen::HouseholderQR<MatrixXd>(random_gaussian(n, n, rng)).householderQ();
        A = q * t * q.transpose();
      }
      const MatrixXd Q = random_symmetric(n, rng);
      const MatrixXd X = solve_lyapunov(A, Q);
      const MatrixXd Xk = kron_lyapunov(A, Q);
      EXPECT_LE((X - Xk).norm(), 1e-10 * Xk.norm()) << "n=" << n << " kind=" << kind;
    }
  }
  for (Index dof = 1; dof <= 4; ++dof) {
    const auto sys = mechanical_system(dof, 1, rng);
    const MatrixXd Q = MatrixXd::Identity(2 * dof, 2 * dof);
    const MatrixXd X = solve_lyapunov(sys.A, Q);
    const MatrixXd Xk = kron_lyapunov(sys.A, Q);
    EXPECT_LE((X - Xk).norm(), 1e-10 * Xk.norm()) << "dof=" << dof;
  }
}

TEST(Lyapunov, ScalarClosedForm) {
  MatrixXd a(1, 1), q(1, 1);
  a << -3.0;
  q << 2.0;
  EXPECT_NEAR(solve_lyapunov(a, q)(0, 0), 1.0 / 3.0, 1e-16);  // 2 a x + q = 0
  a << 0.25;
  EXPECT_NEAR(solve_lyapunov(a, q)(0, 0), -4.0, 1e-15);
}

TEST(Lyapunov, RotatedDiagonalClosedForm) {
  // A = V D V' with V orthogonal: X = V Xd V', (Xd)_ij = -(V' Q V)_ij / (d_i + d_j).
  std::mt19937 rng(302);
  const Index n = 6;
  Eigen::VectorXd d(n);
  d << -1, -2, -3, -0.5, -7, -4;
  const MatrixXd V = Eigen::HouseholderQR<MatrixXd>(random_gaussian(n, n, rng)).householderQ();
  const MatrixXd A = V * d.asDiagonal() * V.transpose();
  const MatrixXd Q = random_symmetric(n, rng);
  const MatrixXd Qd = V.transpose() * Q * V;
  MatrixXd Xd(n, n);
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j) Xd(i, j) = -Qd(i, j) / (d(i) + d(j));
  const MatrixXd Xref = V * Xd * V.transpose();
  EXPECT_LE((solve_lyapunov(A, Q) - Xref).norm(), 1e-13 * Xref.norm());
}

TEST(Lyapunov, DampedOscillatorClosedForm) {
  // A = [[0, 1], [-k, -c]], Q = diag(q1, q2): X = [[x11, x12], [x12, x22]] with
  // x12 = q1 / (2k), x22 = (q1/k + q2) / (2c), x11 = c x12 + k x22.
  const double k = 4.0, c = 0.3, q1 = 1.5, q2 = 0.7;
  MatrixXd A(2, 2), Q = MatrixXd::Zero(2, 2);
  A << 0, 1, -k, -c;
  Q.diagonal() << q1, q2;
  const double x12 = q1 / (2 * k), x22 = (q1 / k + q2) / (2 * c), x11 = c * x12 + k * x22;
  const MatrixXd X = solve_lyapunov(A, Q);
  EXPECT_NEAR(X(0, 0), x11, 1e-13 * x11);
  EXPECT_NEAR(X(0, 1), x12, 1e-13 * x11);
  EXPECT_NEAR(X(1, 0), x12, 1e-13 * x11);
  EXPECT_NEAR(X(1, 1), x22, 1e-13 * x11);
}

TEST(Lyapunov, MechanicalSystemsUpTo200) {
  std::mt19937 rng(303);
  for (Index dof : {1, 6, 20, 35, 100}) {
    const auto sys = mechanical_system(dof, 2, rng);
    const Index n = 2 * dof;
    const MatrixXd Q = MatrixXd::Identity(n, n);
    const MatrixXd X = solve_lyapunov(sys.A, Q);
    EXPECT_LE(residual<double>(sys.A, Q, X), 1e-13) << "n=" << n;
    EXPECT_EQ((X - X.transpose()).norm(), 0.0);
    // Stable A, Q > 0: X > 0.
    EXPECT_EQ(Eigen::LLT<MatrixXd>(X).info(), Eigen::Success) << "n=" << n;
    // B B' right-hand side (controllability Gramian form with A').
    const MatrixXd Qb = sys.B * sys.B.transpose();
    const MatrixXd Xb = solve_lyapunov(sys.A, Qb);
    EXPECT_LE(residual<double>(sys.A, Qb, Xb), 1e-13) << "n=" << n;
  }
}

TEST(Lyapunov, ReusedFactorGivesFreshAnswer) {
  std::mt19937 rng(304);
  const auto sys = mechanical_system(15, 1, rng);
  const RealSchurFactor<double> f(sys.A);
  for (int k = 0; k < 4; ++k) {
    const MatrixXd Q = random_symmetric(30, rng);
    const MatrixXd X = solve_lyapunov(sys.A, Q);
    EXPECT_LE((solve_lyapunov(f, Q) - X).norm(), 1e-14 * X.norm());
  }
}

TEST(Lyapunov, LongDoubleAgreesWithDouble) {
  using LD = long double;
  std::mt19937 rng(305);
  const auto sys = mechanical_system(5, 1, rng);
  const MatrixXd Q = random_spd(10, rng);
  const Mat<LD> Al = sys.A.cast<LD>(), Ql = Q.cast<LD>();
  const Mat<LD> Xl = solve_lyapunov(Al, Ql);
  EXPECT_LE(residual<LD>(Al, Ql, Xl), 1e-16L);
  const MatrixXd X = solve_lyapunov(sys.A, Q);
  EXPECT_LE((Xl.cast<double>() - X).norm(), 1e-12 * X.norm());
  const RealSchurFactor<LD> fl(Al);
  EXPECT_LE((solve_lyapunov(fl, Ql) - Xl).norm(), 1e-17L * Xl.norm());
}

TEST(Lyapunov, FloatSmoke) {
  std::mt19937 rng(306);
  const auto sys = mechanical_system<float>(3, 1, rng);
  const Mat<float> Q = Mat<float>::Identity(6, 6);
  const Mat<float> X = solve_lyapunov(sys.A, Q);
  EXPECT_LE(residual<float>(sys.A, Q, X), 1e-5f);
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

TEST(Lyapunov, PreconditionsThrowDocumentedTypes) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const MatrixXd A = -MatrixXd::Identity(3, 3), Q = MatrixXd::Identity(3, 3);
  MatrixXd An = A, Qn = Q, Qa = Q;
  An(2, 1) = nan;
  Qn(0, 0) = std::numeric_limits<double>::infinity();
  Qa(0, 1) = 0.5;  // not symmetric
  EXPECT_THROW(solve_lyapunov(An, Q), adastab::InvalidArgument);
  expect_argument([&] { solve_lyapunov(An, Q); }, "A");
  expect_argument([&] { solve_lyapunov(A, Qn); }, "Q");
  expect_argument([&] { solve_lyapunov(A, Qa); }, "Q");
  EXPECT_THROW(solve_lyapunov(MatrixXd::Ones(3, 2), Q), adastab::DimensionError);
  EXPECT_THROW(solve_lyapunov(A, MatrixXd::Identity(2, 2)), adastab::DimensionError);
  EXPECT_THROW(solve_lyapunov(A, MatrixXd::Ones(3, 2)), adastab::DimensionError);
  EXPECT_THROW(solve_lyapunov(MatrixXd(0, 0), MatrixXd(0, 0)), adastab::DimensionError);
  const RealSchurFactor<double> f(A);
  EXPECT_THROW(solve_lyapunov(f, Qn), adastab::InvalidArgument);
  EXPECT_THROW(solve_lyapunov(f, Qa), adastab::InvalidArgument);
  EXPECT_THROW(solve_lyapunov(f, MatrixXd::Identity(4, 4)), adastab::DimensionError);
}

TEST(Lyapunov, SingularEquationThrowsNotWellPosed) {
  MatrixXd J(2, 2);
  J << 0, 1, -1, 0;  // eigenvalues +-i sum to 0
  try {
    solve_lyapunov(J, MatrixXd::Identity(2, 2));
    FAIL();
  } catch (const adastab::NotWellPosedError& e) {
    EXPECT_EQ(e.argument(), "A");
    EXPECT_NE(std::string(e.what()).find("A' X + X A + Q = 0"), std::string::npos) << e.what();
  }
  MatrixXd D = MatrixXd::Zero(2, 2);
  D.diagonal() << 1.0, -1.0;  // mirrored pair
  EXPECT_THROW(solve_lyapunov(D, MatrixXd::Identity(2, 2)), adastab::NotWellPosedError);
  EXPECT_THROW(solve_lyapunov(MatrixXd::Zero(3, 3), MatrixXd::Identity(3, 3)), adastab::NotWellPosedError);
  // Undamped mechanical system: eigenvalues on the imaginary axis.
  MatrixXd U(2, 2);
  U << 0, 1, -4, 0;
  EXPECT_THROW(solve_lyapunov(RealSchurFactor<double>(U), MatrixXd::Identity(2, 2)), adastab::NotWellPosedError);
  // Scale-aware: a large, clearly regular A is accepted.
  EXPECT_NO_THROW(solve_lyapunov(MatrixXd(-1e9 * MatrixXd::Identity(2, 2)), MatrixXd::Identity(2, 2)));
}

}  // namespace
