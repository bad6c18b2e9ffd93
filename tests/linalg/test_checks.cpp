// Tests of adastab::linalg spectral_radius, gelfand_bound (Eq. (3.68)) and the
// PBH tests (Eq. (3.37)). Oracles: closed forms (rotation-scaling matrices),
// the bound rho <= ||A^k||^{1/k} and its monotonicity along powers of two,
// classic (un)controllable examples, duality, similarity invariance.
#include <gtest/gtest.h>

#include <adastab/discretize/zoh.hpp>
#include <adastab/linalg/checks.hpp>
#include <cmath>
#include <random>

#include "support/random_systems.hpp"
#include "support/linalg_scalars.hpp"  // long double / float solvers compiled once

namespace {

using namespace adastab::linalg;
using Mat = Eigen::MatrixXd;

Mat rotation_scaling(double r, double theta) {
  Mat A(2, 2);
  A << r * std::cos(theta), -r * std::sin(theta), r * std::sin(theta), r * std::cos(theta);
  return A;
}

Mat blkdiag(const Mat& a, const Mat& b) {
  Mat m = Mat::Zero(a.rows() + b.rows(), a.cols() + b.cols());
  m.topLeftCorner(a.rows(), a.cols()) = a;
  m.bottomRightCorner(b.rows(), b.cols()) = b;
  return m;
}

Mat col(std::initializer_list<double> v) {
  Mat m(v.size(), 1);
  Eigen::Index i = 0;
  for (double x : v) m(i++, 0) = x;
  return m;
}

Mat row(std::initializer_list<double> v) { return col(v).transpose(); }

TEST(SpectralRadius, RotationScalingClosedForm) {
  for (double r : {0.3, 1.0, 2.5, 1e6}) {
    for (double theta : {0.0, 0.4, 1.9, 3.0}) {
      SCOPED_TRACE(r);
      EXPECT_NEAR(spectral_radius(rotation_scaling(r, theta)), r, 1e-14 * r);
    }
  }
  // Block diagonal: the larger radius wins; also after a similarity transform.
  std::mt19937 rng(1);
  const Mat A = blkdiag(rotation_scaling(0.9, 0.7), rotation_scaling(1.3, 2.1));
  const Mat T = Mat::Identity(4, 4) + 0.3 * adastab::test::random_gaussian(4, 4, rng);
  const Mat S = T * A * T.inverse();
  EXPECT_NEAR(spectral_radius(S), 1.3, 1e-13);
}

TEST(GelfandBound, ExactForNormalMatrices) {
  const Mat A = rotation_scaling(0.8, 1.1);
  for (int k : {1, 2, 3, 4, 7, 64, 1000}) {
    SCOPED_TRACE(k);
    EXPECT_NEAR(gelfand_bound(A, k), 0.8, 1e-14);
  }
}

TEST(GelfandBound, UpperBoundDecreasingTowardsRhoOnNonNormalMatrix) {
  Mat A(3, 3);
  A << 0.5, 10.0, -3.0,  //
      0.0, -0.4, 8.0,    //
      0.0, 0.0, 0.3;
  std::mt19937 rng(2);
  const Mat T = Mat::Identity(3, 3) + 0.2 * adastab::test::random_gaussian(3, 3, rng);
  A = T * A * T.inverse();
  const double rho = spectral_radius(A);
  EXPECT_NEAR(rho, 0.5, 1e-12);
  double previous = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= 64; k *= 2) {
    SCOPED_TRACE(k);
    const double g = gelfand_bound(A, k);
    const double gf = gelfand_bound(A, k, GelfandNorm::Frobenius);
    EXPECT_GE(g, rho);
    EXPECT_GE(gf, g * (1 - 1e-14));           // Frobenius >= 2-norm
    EXPECT_LE(g, previous * (1 + 1e-14));     // non-increasing along powers of two
    previous = g;
  }
  EXPECT_GT(gelfand_bound(A, 1), 10.0);                 // far from rho at k = 1
  EXPECT_LT(gelfand_bound(A, 64) - rho, 0.15 * rho);    // close at k = 64
  EXPECT_LT(gelfand_bound(A, 4096) - rho, 0.005 * rho);  // and converging
  for (int k : {3, 5, 6, 7, 13, 100}) EXPECT_GE(gelfand_bound(A, k), rho) << k;
  // Square-and-multiply agrees with an explicit power for a non-power of two.
  Mat A7 = A;
  for (int i = 1; i < 7; ++i) A7 = A7 * A;
  const double g7 = std::pow(Eigen::JacobiSVD<Mat>(A7).singularValues()(0), 1.0 / 7);
  EXPECT_NEAR(gelfand_bound(A, 7), g7, 1e-13 * g7);
}

TEST(GelfandBound, NoOverflowOrUnderflow) {
  // 1e30^64 overflows double; (1e-30)^64 underflows. The bound must not.
  Mat big = 1e30 * rotation_scaling(1.0, 0.3);
  EXPECT_NEAR(gelfand_bound(big, 64), 1e30, 1e30 * 1e-13);
  Mat small(2, 2);
  small << 1e-30, 1e-28, 0.0, 2e-31;
  const double g = gelfand_bound(small, 64);
  EXPECT_GE(g, spectral_radius(small));
  EXPECT_LT(g, 1e-29);
  // Nilpotent: A^2 = 0 exactly.
  Mat nil(2, 2);
  nil << 0, 1, 0, 0;
  EXPECT_EQ(gelfand_bound(nil, 1), 1.0);
  EXPECT_EQ(gelfand_bound(nil, 2), 0.0);
  EXPECT_EQ(gelfand_bound(Mat::Zero(3, 3), 5), 0.0);
}

TEST(Pbh, UnstableModeWithoutInputIsNotStabilisable) {
  // Discrete: mode 1.5 decoupled and not reached by the input.
  const Mat A = blkdiag(col({1.5}), col({0.5}));
  const Mat B = col({0.0, 1.0});
  EXPECT_FALSE(is_stabilizable(A, B));
  EXPECT_FALSE(is_stabilizable(A, B, TimeDomain::Discrete));
  EXPECT_FALSE(is_controllable(A, B));
  // Dual: the same mode unobserved.
  EXPECT_FALSE(is_detectable(A, B.transpose().eval()));
  EXPECT_FALSE(is_observable(A, B.transpose().eval()));
}

TEST(Pbh, StableUncontrollableModeIsStabilisableButNotControllable) {
  const Mat A = blkdiag(col({1.5}), col({0.5}));
  const Mat B = col({1.0, 0.0});
  EXPECT_TRUE(is_stabilizable(A, B));
  EXPECT_FALSE(is_controllable(A, B));
  EXPECT_TRUE(is_detectable(A, B.transpose().eval()));
  EXPECT_FALSE(is_observable(A, B.transpose().eval()));
  // Complex pair: stable rotation (radius 0.9) unreached -> still stabilisable;
  // radius 1.1 unreached -> not.
  const Mat Bc = col({0.0, 0.0, 1.0});
  EXPECT_TRUE(is_stabilizable(blkdiag(rotation_scaling(0.9, 0.5), col({2.0})), Bc));
  EXPECT_FALSE(is_controllable(blkdiag(rotation_scaling(0.9, 0.5), col({2.0})), Bc));
  EXPECT_FALSE(is_stabilizable(blkdiag(rotation_scaling(1.1, 0.5), col({0.2})), Bc));
}

TEST(Pbh, DiscreteVersusContinuous) {
  // Eigenvalue 0.5, unreached: stable in discrete time, unstable in continuous.
  const Mat A = blkdiag(col({0.5}), col({-2.0}));
  const Mat B = col({0.0, 1.0});
  EXPECT_TRUE(is_stabilizable(A, B, TimeDomain::Discrete));
  EXPECT_FALSE(is_stabilizable(A, B, TimeDomain::Continuous));
  EXPECT_TRUE(is_detectable(A, B.transpose().eval(), TimeDomain::Discrete));
  EXPECT_FALSE(is_detectable(A, B.transpose().eval(), TimeDomain::Continuous));
  // Eigenvalue -2 unreached: unstable in discrete time, stable in continuous.
  const Mat B2 = col({1.0, 0.0});
  EXPECT_FALSE(is_stabilizable(A, B2, TimeDomain::Discrete));
  EXPECT_TRUE(is_stabilizable(A, B2, TimeDomain::Continuous));
}

TEST(Pbh, DoubleIntegrator) {
  Mat A(2, 2);
  A << 0, 1, 0, 0;
  EXPECT_TRUE(is_controllable(A, col({0.0, 1.0})));
  EXPECT_FALSE(is_controllable(A, col({1.0, 0.0})));
  EXPECT_TRUE(is_observable(A, row({1.0, 0.0})));
  EXPECT_FALSE(is_observable(A, row({0.0, 1.0})));
  // Continuous: lambda = 0 is marginal and counts -> not detectable.
  EXPECT_FALSE(is_detectable(A, row({0.0, 1.0}), TimeDomain::Continuous));
  EXPECT_TRUE(is_detectable(A, row({1.0, 0.0}), TimeDomain::Continuous));
  // Discrete: this A is nilpotent, hence stable: detectable with any C.
  EXPECT_TRUE(is_detectable(A, row({0.0, 1.0}), TimeDomain::Discrete));
  // Its ZOH discretisation [[1, h], [0, 1]] has lambda = 1 (marginal).
  const auto d = adastab::discretize::zoh(A, col({0.0, 1.0}), 0.1);
  EXPECT_TRUE(is_stabilizable(d.Ad, d.Bd));
  EXPECT_TRUE(is_observable(d.Ad, row({1.0, 0.0})));
  EXPECT_FALSE(is_detectable(d.Ad, row({0.0, 1.0})));
}

TEST(Pbh, RigidBodyModeHiddenBySimilarity) {
  // Discrete rigid-body block [[1, h], [0, 1]] (2x2 Jordan block at 1) not
  // reached by the input, plus a stable random part, then a random similarity
  // transformation: the computed eigenvalues near 1 carry O(sqrt(eps)) errors
  // and must still be tested.
  std::mt19937 rng(3);
  auto sys = adastab::test::mechanical_system(3, 2, rng);
  const auto flex = adastab::discretize::zoh(sys.A, sys.B, 0.05);
  Mat rigid(2, 2);
  rigid << 1.0, 0.05, 0.0, 1.0;
  const Mat A = blkdiag(rigid, flex.Ad);
  Mat B = Mat::Zero(8, 2);
  B.bottomRows(6) = flex.Bd;
  const Mat T = Mat::Identity(8, 8) + 0.3 * adastab::test::random_gaussian(8, 8, rng);
  const Mat Ti = T.inverse();
  const Mat At = T * A * Ti, Bt = T * B;
  EXPECT_TRUE(is_stabilizable(blkdiag(0.5 * rigid, flex.Ad), B));  // rigid part made stable
  EXPECT_FALSE(is_stabilizable(A, B));
  EXPECT_FALSE(is_stabilizable(At, Bt));
  EXPECT_FALSE(is_controllable(At, Bt));
  Mat B2 = B;
  B2(1, 0) = 1.0;  // now the input reaches the rigid-body velocity
  EXPECT_TRUE(is_stabilizable(A, B2));
  EXPECT_TRUE(is_stabilizable(At, (T * B2).eval()));
  EXPECT_TRUE(is_controllable(At, (T * B2).eval()));
  // Continuous analogue: Jordan block at 0.
  Mat rigid_c(2, 2);
  rigid_c << 0, 1, 0, 0;
  const Mat Ac = T * blkdiag(rigid_c, sys.A) * Ti;
  Mat Bc = Mat::Zero(8, 2);
  Bc.bottomRows(6) = sys.B;
  EXPECT_FALSE(is_stabilizable(Ac, (T * Bc).eval(), TimeDomain::Continuous));
  Bc(1, 1) = 1.0;
  EXPECT_TRUE(is_stabilizable(Ac, (T * Bc).eval(), TimeDomain::Continuous));
}

TEST(Pbh, RandomMechanicalSystemsAreControllableAndUnitInvariant) {
  std::mt19937 rng(4);
  for (Eigen::Index dof : {3, 10, 20}) {
    SCOPED_TRACE(dof);
    auto sys = adastab::test::mechanical_system(dof, 1, rng);
    EXPECT_TRUE(is_controllable(sys.A, sys.B));
    EXPECT_TRUE(is_stabilizable(sys.A, sys.B, TimeDomain::Continuous));
    const auto d = adastab::discretize::zoh(sys.A, sys.B, 0.01);
    EXPECT_TRUE(is_controllable(d.Ad, d.Bd));
    EXPECT_TRUE(is_stabilizable(d.Ad, d.Bd));
    // Input units must not matter.
    EXPECT_TRUE(is_controllable(d.Ad, (1e-9 * d.Bd).eval()));
    EXPECT_TRUE(is_controllable(d.Ad, (1e9 * d.Bd).eval()));
    // Observability of the position outputs.
    Mat C = Mat::Zero(dof, 2 * dof);
    C.leftCols(dof).setIdentity();
    EXPECT_TRUE(is_observable(d.Ad, C));
    EXPECT_TRUE(is_detectable(d.Ad, C));
  }
}

// State units must not matter either: a storey with a hydraulic actuator
// (thesis Sec. 5.2, Eqs. (5.36)-(5.44)) with its force state in N (SI:
// ||Ad||_F ~ 1e7 at h = 0.01 s) or in MN (well scaled) is the same system up
// to x_SI = diag(1, 1, 1e6) x_MN. Without state balancing the margins
// tol ||A||_F made every mode with |lambda| >= 0.85 "marginal" in SI.
TEST(Pbh, StateUnitsDoNotMatter) {
  const double m = 1.0e5, k = 1.0e8, c = 2.0e5, a1 = 5.813e9, a2 = 5.464e7, a3 = 1.621e3;
  for (double force_unit : {1.0, 1.0e6}) {
    SCOPED_TRACE(force_unit);
    Mat A(3, 3), B = Mat::Zero(3, 1);
    A << 0, 1, 0, -k / m, -c / m, 6 * force_unit / m, -a1 / force_unit, -a2 / force_unit, -a3;
    B(2, 0) = a1 / force_unit;
    const Mat Cy = A.row(1);  // the floor accelerometer
    const auto d = adastab::discretize::zoh(A, B, 0.01);
    EXPECT_TRUE(is_controllable(d.Ad, d.Bd));
    EXPECT_TRUE(is_observable(d.Ad, Cy));
    EXPECT_TRUE(is_detectable(d.Ad, Cy));
    // A marginal mode that no input reaches and no sensor sees (a decoupled
    // integrator state appended) must still be found.
    Mat A4 = Mat::Zero(4, 4), B4 = Mat::Zero(4, 1), C4 = Mat::Zero(1, 4);
    A4.topLeftCorner(3, 3) = d.Ad;
    A4(3, 3) = 1.0;
    B4.topRows(3) = d.Bd;
    C4.leftCols(3) = Cy;
    EXPECT_FALSE(is_stabilizable(A4, B4));
    EXPECT_FALSE(is_detectable(A4, C4));
  }
}

TEST(Pbh, DualityAndTolerance) {
  std::mt19937 rng(5);
  const Mat A = adastab::test::random_gaussian(5, 5, rng);
  Mat B = Mat::Zero(5, 1);
  const Mat C = adastab::test::random_gaussian(2, 5, rng);
  for (auto dom : {TimeDomain::Discrete, TimeDomain::Continuous}) {
    EXPECT_EQ(is_detectable(A, C, dom), is_stabilizable(A.transpose().eval(), C.transpose().eval(), dom));
  }
  EXPECT_EQ(is_observable(A, C), is_controllable(A.transpose().eval(), C.transpose().eval()));
  // A zero input matrix controls nothing; a zero A with a zero B neither.
  EXPECT_FALSE(is_controllable(A, B));
  EXPECT_FALSE(is_controllable(Mat::Zero(2, 2), Mat::Zero(2, 1)));
  EXPECT_TRUE(is_controllable(Mat::Zero(2, 2), Mat::Identity(2, 2)));
  // A weakly controllable mode: rank decision follows tol.
  Mat Aw = blkdiag(col({1.2}), col({0.3}));
  Mat Bw = col({1e-6, 1.0});
  EXPECT_TRUE(is_stabilizable(Aw, Bw));
  EXPECT_FALSE(is_stabilizable(Aw, Bw, TimeDomain::Discrete, 1e-4));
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

TEST(Checks, PreconditionsThrow) {
  using adastab::DimensionError;
  using adastab::InvalidArgument;
  const Mat A = Mat::Identity(3, 3), B = Mat::Ones(3, 1), C = Mat::Ones(1, 3);
  Mat Anan = A;
  Anan(0, 1) = std::numeric_limits<double>::quiet_NaN();
  const Mat Ans = Mat::Ones(3, 2);

  expect_throw_named<DimensionError>([&] { spectral_radius(Ans); }, "A");
  expect_throw_named<DimensionError>([&] { spectral_radius(Mat(0, 0)); }, "A");
  expect_throw_named<InvalidArgument>([&] { spectral_radius(Anan); }, "A");
  expect_throw_named<DimensionError>([&] { gelfand_bound(Ans, 1); }, "A");
  expect_throw_named<InvalidArgument>([&] { gelfand_bound(Anan, 1); }, "A");
  expect_throw_named<InvalidArgument>([&] { gelfand_bound(A, 0); }, "k");
  expect_throw_named<InvalidArgument>([&] { gelfand_bound(A, -3); }, "k");

  expect_throw_named<DimensionError>([&] { is_stabilizable(Ans, B); }, "A");
  expect_throw_named<InvalidArgument>([&] { is_controllable(Anan, B); }, "A");
  expect_throw_named<DimensionError>([&] { is_stabilizable(A, Mat::Ones(2, 1)); }, "B");
  expect_throw_named<DimensionError>([&] { is_controllable(A, Mat::Ones(4, 1)); }, "B");
  Mat Binf = B;
  Binf(0, 0) = std::numeric_limits<double>::infinity();
  expect_throw_named<InvalidArgument>([&] { is_stabilizable(A, Binf); }, "B");
  expect_throw_named<DimensionError>([&] { is_detectable(A, Mat::Ones(1, 2)); }, "C");
  expect_throw_named<DimensionError>([&] { is_observable(A, Mat::Ones(3, 1)); }, "C");
  Mat Cnan = C;
  Cnan(0, 2) = std::numeric_limits<double>::quiet_NaN();
  expect_throw_named<InvalidArgument>([&] { is_observable(A, Cnan); }, "C");
  expect_throw_named<InvalidArgument>([&] { is_detectable(Anan, C); }, "A");
  for (double tol : {0.0, -1e-3, 1.0, 2.0, std::numeric_limits<double>::quiet_NaN()}) {
    expect_throw_named<InvalidArgument>([&] { is_stabilizable(A, B, TimeDomain::Discrete, tol); }, "tol");
    expect_throw_named<InvalidArgument>([&] { is_controllable(A, B, tol); }, "tol");
    expect_throw_named<InvalidArgument>([&] { is_detectable(A, C, TimeDomain::Continuous, tol); }, "tol");
    expect_throw_named<InvalidArgument>([&] { is_observable(A, C, tol); }, "tol");
  }
}

TEST(Checks, FloatAndLongDoubleSmoke) {
  Eigen::MatrixXf A(2, 2), B(2, 1), C(1, 2);
  A << 0, 1, 0, 0;
  B << 0, 1;
  C << 0, 1;
  EXPECT_TRUE(is_controllable(A, B));
  EXPECT_FALSE(is_observable(A, C));
  EXPECT_TRUE(is_stabilizable(A, B, TimeDomain::Continuous, 1e-3f));
  EXPECT_FALSE(is_detectable(A, C, TimeDomain::Continuous));
  const Eigen::MatrixXf R = rotation_scaling(0.7, 0.3).cast<float>();
  EXPECT_NEAR(spectral_radius(R), 0.7f, 1e-6f);
  EXPECT_NEAR(gelfand_bound(R, 8), 0.7f, 1e-5f);
  using LMat = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const LMat Rl = rotation_scaling(0.7, 0.3).cast<long double>();
  EXPECT_NEAR(static_cast<double>(spectral_radius(Rl)), 0.7, 1e-15);
  EXPECT_NEAR(static_cast<double>(gelfand_bound(Rl, 3, GelfandNorm::Frobenius)), 0.7 * std::pow(2.0, 1.0 / 6),
              1e-15);
  EXPECT_TRUE(is_controllable(A.cast<long double>().eval(), B.cast<long double>().eval()));
}

}  // namespace
