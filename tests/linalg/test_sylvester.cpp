// Tests for RealSchurFactor, solve_sylvester and solve_stein_sylvester.
// Oracles: the dense Kronecker-product solve (FullPivLU on the nm x nm
// operator), the residual, and exactly known solutions.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "adastab/linalg/schur.hpp"
#include "adastab/linalg/sylvester.hpp"
#include "support/random_systems.hpp"
#include "support/linalg_scalars.hpp"  // long double / float solvers compiled once

namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using adastab::linalg::RealSchurFactor;
using adastab::linalg::solve_stein_sylvester;
using adastab::linalg::solve_sylvester;
using adastab::test::random_gaussian;

template <typename S>
using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;

MatrixXd kron(const MatrixXd& a, const MatrixXd& b) {
  MatrixXd k(a.rows() * b.rows(), a.cols() * b.cols());
  for (Index i = 0; i < a.rows(); ++i)
    for (Index j = 0; j < a.cols(); ++j) k.block(i * b.rows(), j * b.cols(), b.rows(), b.cols()) = a(i, j) * b;
  return k;
}

// vec(A X + X B) = (I (x) A + B' (x) I) vec X
MatrixXd kron_sylvester(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C) {
  const Index n = A.rows(), m = B.rows();
  const MatrixXd K = kron(MatrixXd::Identity(m, m), A) + kron(B.transpose(), MatrixXd::Identity(n, n));
  const Eigen::VectorXd x = K.fullPivLu().solve(C.reshaped());
  return x.reshaped(n, m);
}

// vec(X - A X B) = (I - B' (x) A) vec X
MatrixXd kron_stein_sylvester(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C) {
  const Index n = A.rows(), m = B.rows();
  const MatrixXd K = MatrixXd::Identity(n * m, n * m) - kron(B.transpose(), A);
  const Eigen::VectorXd x = K.fullPivLu().solve(C.reshaped());
  return x.reshaped(n, m);
}

template <typename S>
S sylvester_residual(const Mat<S>& A, const Mat<S>& B, const Mat<S>& C, const Mat<S>& X) {
  return (A * X + X * B - C).norm() / (A.norm() * X.norm() + X.norm() * B.norm() + C.norm());
}

template <typename S>
S stein_sylvester_residual(const Mat<S>& A, const Mat<S>& B, const Mat<S>& C, const Mat<S>& X) {
  return (X - A * X * B - C).norm() / (X.norm() + A.norm() * X.norm() * B.norm() + C.norm());
}

int count_2x2_blocks(const RealSchurFactor<double>& f) {
  int c = 0;
  for (Index k = 0; k < f.block_count(); ++k) c += f.block_size(k) == 2;
  return c;
}

// Random n x n matrix of one of several kinds: 0 shifted right (Re lambda >
// 0), 1 shifted left, 2 non-normal (large strictly upper part, rotated).
MatrixXd test_matrix(Index n, int kind, std::mt19937& rng) {
  MatrixXd g = random_gaussian(n, n, rng);
  const double s = 2.0 * std::sqrt(double(n)) + 1.0;
  switch (kind) {
    case 0:
      return g + s * MatrixXd::Identity(n, n);
    case 1:
      return g - s * MatrixXd::Identity(n, n);
    default: {
      MatrixXd t = g.triangularView<Eigen::StrictlyUpper>();
      t *= 10.0;
      // 2x2 rotation blocks on the diagonal give complex pairs.
      for (Index i = 0; i + 1 < n; i += 2) {
        t(i, i) = t(i + 1, i + 1) = s;
        t(i, i + 1) = 3.0;
        t(i + 1, i) = -2.0;
      }
      if (n % 2) t(n - 1, n - 1) = s;
      const MatrixXd q = Eigen::HouseholderQR<MatrixXd>(random_gaussian(n, n, rng)).householderQ();
      return q * t * q.transpose();
    }
  }
}

// ----------------------------------------------------------------------------
// RealSchurFactor
// ----------------------------------------------------------------------------

TEST(RealSchurFactor, ReconstructsAndPartitions) {
  std::mt19937 rng(11);
  for (Index n : {1, 2, 3, 5, 8, 20, 69}) {
    const MatrixXd A = random_gaussian(n, n, rng);
    const RealSchurFactor<double> f(A);
    ASSERT_EQ(f.size(), n);
    EXPECT_LE((f.U() * f.T() * f.U().transpose() - A).norm(), 1e-13 * A.norm() * n);
    EXPECT_LE((f.U().transpose() * f.U() - MatrixXd::Identity(n, n)).norm(), 1e-13 * n);
    // Blocks tile 0..n and a subdiagonal entry is non-zero only inside a 2x2 block.
    Index next = 0;
    for (Index k = 0; k < f.block_count(); ++k) {
      const Index s = f.block_start(k), w = f.block_size(k);
      ASSERT_EQ(s, next);
      ASSERT_TRUE(w == 1 || w == 2);
      if (w == 2) { EXPECT_NE(f.T()(s + 1, s), 0.0); }
      if (s + w < n) { EXPECT_EQ(f.T()(s + w, s + w - 1), 0.0); }
      next = s + w;
    }
    EXPECT_EQ(next, n);
    EXPECT_EQ(f.T().triangularView<Eigen::StrictlyLower>().toDenseMatrix().diagonal(-1).size(), n - 1);
    for (Index i = 0; i < n; ++i)
      for (Index j = 0; j + 1 < i; ++j) EXPECT_EQ(f.T()(i, j), 0.0);
    // Eigenvalues agree with Eigen's EigenSolver (as multisets).
    Eigen::VectorXcd ref = Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues();
    Eigen::VectorXcd got = f.eigenvalues();
    for (Index i = 0; i < n; ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (Index j = 0; j < n; ++j) best = std::min(best, std::abs(ref(i) - got(j)));
      EXPECT_LE(best, 1e-10 * A.norm());
    }
    EXPECT_NEAR(f.norm(), A.norm(), 1e-12 * A.norm());
  }
}

TEST(RealSchurFactor, TransposedFactorsTheTranspose) {
  std::mt19937 rng(12);
  for (Index n : {1, 2, 7, 30}) {
    const MatrixXd A = random_gaussian(n, n, rng);
    const RealSchurFactor<double> f(A);
    const RealSchurFactor<double> ft = f.transposed();
    EXPECT_LE((ft.U() * ft.T() * ft.U().transpose() - A.transpose()).norm(), 1e-13 * A.norm() * n);
    for (Index i = 0; i < n; ++i)
      for (Index j = 0; j + 1 < i; ++j) EXPECT_EQ(ft.T()(i, j), 0.0);
    ASSERT_EQ(ft.block_count(), f.block_count());
    for (Index k = 0; k < ft.block_count(); ++k) {
      if (ft.block_size(k) == 2) { EXPECT_NE(ft.T()(ft.block_start(k) + 1, ft.block_start(k)), 0.0); }
      if (ft.block_start(k) + ft.block_size(k) < n) {
        EXPECT_EQ(ft.T()(ft.block_start(k) + ft.block_size(k), ft.block_start(k) + ft.block_size(k) - 1), 0.0);
      }
    }
  }
}

TEST(RealSchurFactor, Preconditions) {
  MatrixXd A = MatrixXd::Identity(3, 3);
  A(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(RealSchurFactor<double>{A}, adastab::InvalidArgument);
  EXPECT_THROW(RealSchurFactor<double>(MatrixXd::Ones(2, 3)), adastab::DimensionError);
  EXPECT_THROW(RealSchurFactor<double>(MatrixXd(0, 0)), adastab::DimensionError);
  try {
    RealSchurFactor<double> f(MatrixXd::Ones(2, 3), "B");
    FAIL();
  } catch (const adastab::DimensionError& e) {
    EXPECT_EQ(e.argument(), "B");
  }
  RealSchurFactor g(MatrixXd::Identity(2, 2));  // deduction guide
  EXPECT_EQ(g.size(), 2);
}

// ----------------------------------------------------------------------------
// Sylvester: Kronecker oracle
// ----------------------------------------------------------------------------

TEST(Sylvester, MatchesKroneckerOnSmallRandomCases) {
  std::mt19937 rng(2024);
  int blocks = 0;
  for (Index n = 1; n <= 8; ++n) {
    for (Index m = 1; m <= 8; ++m) {
      for (int ka = 0; ka < 3; ++ka) {
        // A and B on the same side of the imaginary axis: lambda + mu != 0.
        const int kb = ka == 1 ? 1 : (m % 2 ? 0 : 2);
        const MatrixXd A = test_matrix(n, ka, rng);
        const MatrixXd B = test_matrix(m, kb, rng);
        const MatrixXd C = random_gaussian(n, m, rng);
        const MatrixXd X = solve_sylvester(A, B, C);
        const MatrixXd Xk = kron_sylvester(A, B, C);
        EXPECT_LE((X - Xk).norm(), 1e-10 * Xk.norm()) << "n=" << n << " m=" << m << " kind=" << ka;
        blocks += count_2x2_blocks(RealSchurFactor<double>(A)) + count_2x2_blocks(RealSchurFactor<double>(B));
      }
    }
  }
  EXPECT_GT(blocks, 100);  // the 2x2 block paths were exercised
}

TEST(SteinSylvester, MatchesKroneckerOnSmallRandomCases) {
  std::mt19937 rng(2025);
  for (Index n = 1; n <= 8; ++n) {
    for (Index m = 1; m <= 8; ++m) {
      for (int kind = 0; kind < 3; ++kind) {
        MatrixXd A, B;
        const double rn = std::sqrt(double(n)) + 1.0, rm = std::sqrt(double(m)) + 1.0;
        if (kind == 0) {  // both contractive
          A = 0.7 / rn * random_gaussian(n, n, rng);
          B = 0.7 / rm * random_gaussian(m, m, rng);
        } else if (kind == 1) {  // A expansive, B strongly contractive
          A = 3.0 * MatrixXd::Identity(n, n) + 0.5 / rn * random_gaussian(n, n, rng);
          B = 0.1 / rm * random_gaussian(m, m, rng);
        } else {  // non-normal, scaled to spectral radius ~0.5
          A = test_matrix(n, 2, rng);
          A /= 2.0 * (2.0 * std::sqrt(double(n)) + 4.0);
          B = 0.7 / rm * random_gaussian(m, m, rng);
        }
        const MatrixXd C = random_gaussian(n, m, rng);
        const MatrixXd X = solve_stein_sylvester(A, B, C);
        const MatrixXd Xk = kron_stein_sylvester(A, B, C);
        EXPECT_LE((X - Xk).norm(), 1e-10 * Xk.norm()) << "n=" << n << " m=" << m << " kind=" << kind;
      }
    }
  }
}

TEST(Sylvester, ExactSolutionOfTriangularSystem) {
  // A = diag(1, 2), B = diag(3, 5): X_ij = C_ij / (a_i + b_j).
  MatrixXd A = MatrixXd::Zero(2, 2), B = MatrixXd::Zero(2, 2), C(2, 2);
  A.diagonal() << 1, 2;
  B.diagonal() << 3, 5;
  C << 4, 6, 5, 7;
  const MatrixXd X = solve_sylvester(A, B, C);
  EXPECT_NEAR(X(0, 0), 1.0, 1e-15);
  EXPECT_NEAR(X(0, 1), 1.0, 1e-15);
  EXPECT_NEAR(X(1, 0), 1.0, 1e-15);
  EXPECT_NEAR(X(1, 1), 1.0, 1e-15);
  const MatrixXd Y = solve_stein_sylvester(A, B, C);  // Y_ij = C_ij / (1 - a_i b_j)
  EXPECT_NEAR(Y(0, 0), 4.0 / (1 - 3), 1e-14);
  EXPECT_NEAR(Y(1, 1), 7.0 / (1 - 10), 1e-14);
}

// ----------------------------------------------------------------------------
// Residuals on larger cases
// ----------------------------------------------------------------------------

TEST(Sylvester, SmallResidualUpTo200) {
  std::mt19937 rng(7);
  const std::pair<Index, Index> sizes[] = {{30, 20}, {69, 9}, {9, 69}, {200, 9}, {120, 200}, {200, 200}};
  for (auto [n, m] : sizes) {
    const MatrixXd A = random_gaussian(n, n, rng);
    const MatrixXd B = random_gaussian(m, m, rng);
    const MatrixXd C = random_gaussian(n, m, rng);
    const MatrixXd X = solve_sylvester(A, B, C);
    EXPECT_LE(sylvester_residual<double>(A, B, C, X), 1e-13) << n << "x" << m;
    // Non-normal pair.
    const MatrixXd An = test_matrix(n, 2, rng), Bn = test_matrix(m, 0, rng);
    const MatrixXd Xn = solve_sylvester(An, Bn, C);
    EXPECT_LE(sylvester_residual<double>(An, Bn, C, Xn), 1e-13) << n << "x" << m;
  }
}

TEST(SteinSylvester, SmallResidualUpTo200) {
  std::mt19937 rng(8);
  const std::pair<Index, Index> sizes[] = {{30, 20}, {69, 9}, {200, 9}, {200, 200}};
  for (auto [n, m] : sizes) {
    const MatrixXd A = random_gaussian(n, n, rng) / std::sqrt(double(n));
    const MatrixXd B = 0.8 * random_gaussian(m, m, rng) / std::sqrt(double(m));
    const MatrixXd C = random_gaussian(n, m, rng);
    const MatrixXd X = solve_stein_sylvester(A, B, C);
    EXPECT_LE(stein_sylvester_residual<double>(A, B, C, X), 1e-13) << n << "x" << m;
  }
}

// ----------------------------------------------------------------------------
// Reuse of a factorisation, argument kinds
// ----------------------------------------------------------------------------

TEST(Sylvester, ReusedFactorGivesFreshAnswer) {
  std::mt19937 rng(9);
  const Index n = 40, m = 7;
  const MatrixXd A = test_matrix(n, 2, rng), B = test_matrix(m, 0, rng);
  const RealSchurFactor<double> fa(A), fb(B);
  for (int k = 0; k < 4; ++k) {
    const MatrixXd C = random_gaussian(n, m, rng);
    const MatrixXd X = solve_sylvester(A, B, C);
    EXPECT_LE((solve_sylvester(fa, B, C) - X).norm(), 1e-14 * X.norm());
    EXPECT_LE((solve_sylvester(A, fb, C) - X).norm(), 1e-14 * X.norm());
    EXPECT_LE((solve_sylvester(fa, fb, C) - X).norm(), 1e-14 * X.norm());
    const MatrixXd Y = solve_stein_sylvester(A / 50.0, B / 20.0, C);
    const RealSchurFactor<double> ga(MatrixXd(A / 50.0)), gb(MatrixXd(B / 20.0));
    EXPECT_LE((solve_stein_sylvester(ga, MatrixXd(B / 20.0), C) - Y).norm(), 1e-14 * Y.norm());
    EXPECT_LE((solve_stein_sylvester(MatrixXd(A / 50.0), gb, C) - Y).norm(), 1e-14 * Y.norm());
    EXPECT_LE((solve_stein_sylvester(ga, gb, C) - Y).norm(), 1e-14 * Y.norm());
  }
}

TEST(Sylvester, AcceptsExpressionsBlocksAndRefs) {
  std::mt19937 rng(10);
  const MatrixXd big = random_gaussian(12, 12, rng) + 10.0 * MatrixXd::Identity(12, 12);
  const MatrixXd B = test_matrix(3, 0, rng);
  const MatrixXd C = random_gaussian(5, 3, rng);
  const MatrixXd A = big.topLeftCorner(5, 5);
  const MatrixXd X = solve_sylvester(A, B, C);
  EXPECT_LE((solve_sylvester(big.topLeftCorner(5, 5), B, C) - X).norm(), 1e-14 * X.norm());
  const Eigen::Ref<const MatrixXd> ra(A), rb(B), rc(C);
  EXPECT_LE((solve_sylvester(ra, rb, rc) - X).norm(), 1e-14 * X.norm());
  const MatrixXd Xt = solve_sylvester(B.transpose(), A.transpose(), C.transpose());
  EXPECT_LE((Xt - X.transpose()).norm(), 1e-12 * X.norm());
  EXPECT_LE((solve_sylvester(2.0 * A, 2.0 * B, 2.0 * C) - X).norm(), 1e-13 * X.norm());
}

// ----------------------------------------------------------------------------
// Other scalar types
// ----------------------------------------------------------------------------

TEST(Sylvester, LongDoubleAgreesWithDouble) {
  using LD = long double;
  std::mt19937 rng(13);
  const Index n = 10, m = 6;
  const MatrixXd A = test_matrix(n, 2, rng), B = test_matrix(m, 0, rng), C = random_gaussian(n, m, rng);
  const Mat<LD> Al = A.cast<LD>(), Bl = B.cast<LD>(), Cl = C.cast<LD>();
  const Mat<LD> Xl = solve_sylvester(Al, Bl, Cl);
  EXPECT_LE(sylvester_residual<LD>(Al, Bl, Cl, Xl), 1e-16L);
  const MatrixXd X = solve_sylvester(A, B, C);
  EXPECT_LE((Xl.cast<double>() - X).norm(), 1e-12 * X.norm());
  const Mat<LD> Yl = solve_stein_sylvester(Mat<LD>(Al / 60.0L), Bl / 20.0L, Cl);
  EXPECT_LE(stein_sylvester_residual<LD>(Mat<LD>(Al / 60.0L), Mat<LD>(Bl / 20.0L), Cl, Yl), 1e-16L);
  const RealSchurFactor<LD> fl(Al);
  EXPECT_LE((solve_sylvester(fl, Bl, Cl) - Xl).norm(), 1e-17L * Xl.norm());
}

TEST(Sylvester, FloatSmoke) {
  std::mt19937 rng(14);
  const Index n = 6, m = 4;
  const Mat<float> A = test_matrix(n, 2, rng).cast<float>(), B = test_matrix(m, 0, rng).cast<float>();
  const Mat<float> C = random_gaussian<float>(n, m, rng);
  const Mat<float> X = solve_sylvester(A, B, C);
  EXPECT_LE(sylvester_residual<float>(A, B, C, X), 1e-5f);
  const Mat<float> Y = solve_stein_sylvester(Mat<float>(A / 40.0f), Mat<float>(B / 20.0f), C);
  EXPECT_LE(stein_sylvester_residual<float>(Mat<float>(A / 40.0f), Mat<float>(B / 20.0f), C, Y), 1e-5f);
}

// ----------------------------------------------------------------------------
// Preconditions
// ----------------------------------------------------------------------------

template <typename F>
void expect_argument(F&& f, const std::string& name) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one naming " << name;
  } catch (const adastab::InvalidArgument& e) {
    EXPECT_EQ(e.argument(), name) << e.what();
  }
}

TEST(Sylvester, PreconditionsThrowDocumentedTypes) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const MatrixXd A = 2.0 * MatrixXd::Identity(3, 3), B = 3.0 * MatrixXd::Identity(2, 2);
  const MatrixXd C = MatrixXd::Ones(3, 2);
  MatrixXd An = A, Bn = B, Cn = C;
  An(0, 1) = nan;
  Bn(1, 1) = inf;
  Cn(2, 0) = nan;
  for (int stein = 0; stein < 2; ++stein) {
    auto solve = [stein](const MatrixXd& a, const MatrixXd& b, const MatrixXd& c) {
      return stein ? solve_stein_sylvester(a, b, c) : solve_sylvester(a, b, c);
    };
    EXPECT_THROW(solve(An, B, C), adastab::InvalidArgument);
    expect_argument([&] { solve(An, B, C); }, "A");
    expect_argument([&] { solve(A, Bn, C); }, "B");
    expect_argument([&] { solve(A, B, Cn); }, "C");
    EXPECT_THROW(solve(MatrixXd::Ones(3, 2), B, C), adastab::DimensionError);
    EXPECT_THROW(solve(A, MatrixXd::Ones(2, 3), C), adastab::DimensionError);
    EXPECT_THROW(solve(A, B, MatrixXd::Ones(2, 3)), adastab::DimensionError);
    expect_argument([&] { solve(A, B, MatrixXd::Ones(2, 3)); }, "C");
    EXPECT_THROW(solve(MatrixXd(0, 0), B, MatrixXd(0, 2)), adastab::DimensionError);
    // Factor overloads check the remaining arguments too.
    const RealSchurFactor<double> fa(A), fb(B);
    EXPECT_THROW(solve_sylvester(fa, fb, Cn), adastab::InvalidArgument);
    EXPECT_THROW(solve_sylvester(fa, fb, MatrixXd::Ones(2, 2)), adastab::DimensionError);
    EXPECT_THROW(solve_sylvester(fa, Bn, C), adastab::InvalidArgument);
    EXPECT_THROW(solve_stein_sylvester(An, fb, C), adastab::InvalidArgument);
    EXPECT_THROW(solve_stein_sylvester(fa, MatrixXd::Ones(3, 3), C), adastab::DimensionError);
  }
}

TEST(Sylvester, SingularEquationsThrowNotWellPosed) {
  // lambda(A) + mu(B) = 0.
  EXPECT_THROW(solve_sylvester(MatrixXd::Identity(2, 2), MatrixXd(-MatrixXd::Identity(3, 3)), MatrixXd::Ones(2, 3)),
               adastab::NotWellPosedError);
  MatrixXd J(2, 2);
  J << 0, 1, -1, 0;  // eigenvalues +-i: i + (-i) = 0
  EXPECT_THROW(solve_sylvester(J, J, MatrixXd::Ones(2, 2)), adastab::NotWellPosedError);
  EXPECT_THROW(solve_sylvester(MatrixXd::Zero(1, 1), MatrixXd::Zero(1, 1), MatrixXd::Ones(1, 1)),
               adastab::NotWellPosedError);
  // Scale-aware: a large well-posed pair is accepted, a relative 1e-17 gap is not.
  MatrixXd a(1, 1), b(1, 1);
  a << 1e8;
  b << -1e8 * (1 + 1e-17);
  EXPECT_THROW(solve_sylvester(a, b, MatrixXd::Ones(1, 1)), adastab::NotWellPosedError);
  b << -0.5e8;
  EXPECT_NO_THROW(solve_sylvester(a, b, MatrixXd::Ones(1, 1)));
  // Similarity-transformed singular pair (non-diagonal Schur forms).
  std::mt19937 rng(15);
  const MatrixXd q = Eigen::HouseholderQR<MatrixXd>(random_gaussian(4, 4, rng)).householderQ();
  MatrixXd D = MatrixXd::Zero(4, 4);
  D.diagonal() << 1, 2, -3, 4;
  const MatrixXd Aq = q * D * q.transpose();
  MatrixXd Bd = MatrixXd::Zero(2, 2);
  Bd.diagonal() << 3, 7;
  try {
    solve_sylvester(Aq, Bd, MatrixXd::Ones(4, 2));
    FAIL();
  } catch (const adastab::NotWellPosedError& e) {
    EXPECT_EQ(e.argument(), "A and B");
    EXPECT_NE(std::string(e.what()).find("A X + X B = C"), std::string::npos) << e.what();
  }
  // Stein-Sylvester: lambda mu = 1.
  EXPECT_THROW(solve_stein_sylvester(MatrixXd(2.0 * MatrixXd::Identity(2, 2)), MatrixXd(0.5 * MatrixXd::Identity(2, 2)),
                                     MatrixXd::Ones(2, 2)),
               adastab::NotWellPosedError);
  // Rotation: e^{it} e^{-it} = 1.
  MatrixXd R(2, 2);
  R << std::cos(0.3), std::sin(0.3), -std::sin(0.3), std::cos(0.3);
  EXPECT_THROW(solve_stein_sylvester(R, R, MatrixXd::Ones(2, 2)), adastab::NotWellPosedError);
  const RealSchurFactor<double> fr(R);
  EXPECT_THROW(solve_stein_sylvester(fr, fr, MatrixXd::Ones(2, 2)), adastab::NotWellPosedError);
  EXPECT_THROW(solve_sylvester(RealSchurFactor<double>(J), J, MatrixXd::Ones(2, 2)), adastab::NotWellPosedError);
}

}  // namespace
