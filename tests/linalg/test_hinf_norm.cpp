// hinf_norm / hinf_norm_discrete: closed forms (first order, lightly damped
// second order, discrete first order), a brute-force frequency sweep on random
// stable systems (the oracle evaluates G(i w) by its own dense solve), state
// scaling invariance, the zero and static cases, and every precondition.
#include "adastab/linalg/hinf_norm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <random>

#include "support/random_systems.hpp"
#include "support/linalg_scalars.hpp"  // long double / float solvers compiled once

namespace {
using adastab::linalg::hinf_norm;
using adastab::linalg::hinf_norm_discrete;
using adastab::linalg::HinfNormOptions;
using Mat = Eigen::MatrixXd;
using CMat = Eigen::MatrixXcd;
using Complex = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;

// Oracle: sigma_max(C (s I - A)^-1 B + D) by a dense complex solve (no
// balancing, no shared code with the library).
double sigma_at(const Mat& A, const Mat& B, const Mat& C, const Mat& D, Complex s) {
  CMat M = s * CMat::Identity(A.rows(), A.cols()) - A.cast<Complex>();
  CMat G = C.cast<Complex>() * M.fullPivLu().solve(B.cast<Complex>()) + D.cast<Complex>();
  return Eigen::JacobiSVD<CMat>(G).singularValues()(0);
}

// Oracle: dense logarithmic sweep, then golden-section refinement around the
// best few grid points. f(w) is sigma_max at frequency w.
template <typename F>
double sweep_max(F f, double wlo, double whi, int points) {
  std::vector<double> w(points), v(points);
  for (int i = 0; i < points; ++i) {
    w[i] = wlo * std::pow(whi / wlo, double(i) / (points - 1));
    v[i] = f(w[i]);
  }
  double best = *std::max_element(v.begin(), v.end());
  for (int i = 1; i + 1 < points; ++i) {
    if (!(v[i] >= v[i - 1] && v[i] >= v[i + 1])) continue;
    if (v[i] < 0.5 * best) continue;
    double a = w[i - 1], b = w[i + 1];
    const double g = (std::sqrt(5.0) - 1) / 2;
    double c = b - g * (b - a), d = a + g * (b - a);
    double fc = f(c), fd = f(d);
    for (int k = 0; k < 80; ++k) {
      if (fc > fd) {
        b = d;
        d = c;
        fd = fc;
        c = b - g * (b - a);
        fc = f(c);
      } else {
        a = c;
        c = d;
        fc = fd;
        d = a + g * (b - a);
        fd = f(d);
      }
    }
    best = std::max({best, fc, fd});
  }
  return best;
}

Mat scalar(double v) { return Mat::Constant(1, 1, v); }

TEST(HinfNorm, FirstOrderLowPass) {
  HinfNormOptions<double> o;
  o.relative_tolerance = 1e-10;
  for (double a : {1e-3, 0.5, 1.0, 7.0, 1e4}) {
    // G = 1/(s + a): peak 1/a at w = 0.
    const auto r = hinf_norm(scalar(-a), scalar(1.0), scalar(1.0), scalar(0.0), o);
    ASSERT_TRUE(r.converged);
    EXPECT_NEAR(r.norm, 1.0 / a, 1e-10 / a) << "a = " << a;
    EXPECT_GE(r.upper_bound, 1.0 / a * (1 - 1e-14));
    EXPECT_LE(r.upper_bound, 1.0 / a * (1 + 3e-10));
    EXPECT_EQ(r.peak_frequency, 0.0);
  }
  // G = d + k/(s + a), d, k > 0: peak d + k/a at w = 0.
  const auto r = hinf_norm(scalar(-2.0), scalar(3.0), scalar(1.0), scalar(0.25), o);
  EXPECT_NEAR(r.norm, 0.25 + 1.5, 1e-9);
  // G = d - k/(s + a) with k/a > 2d: |G(0)| = k/a - d, |G(inf)| = d.
  const auto r2 = hinf_norm(scalar(-1.0), scalar(-3.0), scalar(1.0), scalar(1.0), o);
  EXPECT_NEAR(r2.norm, 2.0, 1e-9);
}

TEST(HinfNorm, LightlyDampedSecondOrderPeak) {
  HinfNormOptions<double> o;
  o.relative_tolerance = 1e-10;
  const double wn = 3.0;
  for (double zeta : {1e-3, 0.01, 0.05, 0.2, 0.5}) {
    // G = wn^2 / (s^2 + 2 zeta wn s + wn^2): peak 1/(2 zeta sqrt(1 - zeta^2))
    // at w = wn sqrt(1 - 2 zeta^2).
    Mat A(2, 2), B(2, 1), C(1, 2);
    A << 0, 1, -wn * wn, -2 * zeta * wn;
    B << 0, wn * wn;
    C << 1, 0;
    const auto r = hinf_norm(A, B, C, scalar(0.0), o);
    const double peak = 1.0 / (2 * zeta * std::sqrt(1 - zeta * zeta));
    const double wpeak = wn * std::sqrt(1 - 2 * zeta * zeta);
    ASSERT_TRUE(r.converged) << zeta;
    EXPECT_NEAR(r.norm / peak, 1.0, 1e-9) << "zeta = " << zeta;
    EXPECT_LE(r.norm, peak * (1 + 1e-12));
    EXPECT_GE(r.upper_bound, peak * (1 - 1e-12));
    EXPECT_NEAR(r.peak_frequency / wpeak, 1.0, 1e-4) << "zeta = " << zeta;
    EXPECT_LE(r.iterations, 10);
  }
}

TEST(HinfNorm, RandomStableSystemsAgreeWithFrequencySweep) {
  std::mt19937 rng(20240611);
  for (int trial = 0; trial < 6; ++trial) {
    const int dof = 2 + trial % 3, m = 1 + trial % 2, p = 1 + (trial + 1) % 3;
    const auto sys = adastab::test::mechanical_system(dof, m, rng);
    const Mat C = adastab::test::random_gaussian(p, 2 * dof, rng);
    const Mat D = (trial % 2 == 0) ? Mat(0.3 * adastab::test::random_gaussian(p, m, rng)) : Mat::Zero(p, m);
    HinfNormOptions<double> o;
    o.relative_tolerance = 1e-9;
    const auto r = hinf_norm(sys.A, sys.B, C, D, o);
    ASSERT_TRUE(r.converged);
    const auto f = [&](double w) { return sigma_at(sys.A, sys.B, C, D, Complex(0, w)); };
    const double brute = std::max(sweep_max(f, 1e-3, 1e3, 6000), D.size() ? Eigen::JacobiSVD<Mat>(D).singularValues()(0) : 0.0);
    EXPECT_NEAR(r.norm / brute, 1.0, 1e-7) << "trial " << trial;
    EXPECT_GE(r.upper_bound, brute * (1 - 1e-12)) << "trial " << trial;
    // The reported peak is attained.
    if (std::isfinite(r.peak_frequency)) {
      EXPECT_NEAR(f(r.peak_frequency) / r.norm, 1.0, 1e-12);
    }
  }
}

TEST(HinfNorm, InvariantUnderBadlyScaledStateCoordinates) {
  std::mt19937 rng(7);
  const auto sys = adastab::test::mechanical_system(3, 2, rng);
  const Mat C = adastab::test::random_gaussian(2, 6, rng);
  const Mat D = Mat::Zero(2, 2);
  Eigen::VectorXd t(6);
  t << 1e-6, 1.0, 1e5, 1e-3, 1e8, 10.0;  // x = T x~ with wildly different units
  const Mat A2 = t.cwiseInverse().asDiagonal() * sys.A * t.asDiagonal();
  const Mat B2 = 1e7 * (t.cwiseInverse().asDiagonal() * sys.B);
  const Mat C2 = 1e-4 * (C * t.asDiagonal());
  const auto r1 = hinf_norm(sys.A, sys.B, C, D);
  const auto r2 = hinf_norm(A2, B2, C2, D);
  EXPECT_NEAR(r2.norm / (1e3 * r1.norm), 1.0, 1e-6);
}

TEST(HinfNorm, ZeroAndStaticSystems) {
  Mat A(2, 2);
  A << -1, 2, -2, -1;
  const auto r0 = hinf_norm(A, Mat::Zero(2, 1), Mat::Ones(1, 2), Mat::Zero(1, 1));
  EXPECT_TRUE(r0.converged);
  EXPECT_EQ(r0.norm, 0.0);
  Mat D(2, 1);
  D << 3, 4;
  const auto rs = hinf_norm(A, Mat::Zero(2, 1), Mat::Zero(2, 2), D);
  EXPECT_NEAR(rs.norm, 5.0, 1e-12);
  EXPECT_TRUE(std::isinf(rs.peak_frequency));
  const auto re = hinf_norm(A, Mat::Zero(2, 0), Mat::Zero(1, 2), Mat::Zero(1, 0));
  EXPECT_EQ(re.norm, 0.0);
}

TEST(HinfNorm, FloatCompilesAndIsAccurate) {
  Eigen::MatrixXf A(1, 1), B(1, 1), C(1, 1), D(1, 1);
  A << -4.0f;
  B << 1.0f;
  C << 2.0f;
  D << 0.0f;
  HinfNormOptions<float> o;
  o.relative_tolerance = 1e-4f;
  const auto r = hinf_norm(A, B, C, D, o);
  EXPECT_NEAR(r.norm, 0.5f, 1e-4f);
}

TEST(HinfNormDiscrete, FirstOrderClosedForms) {
  HinfNormOptions<double> o;
  o.relative_tolerance = 1e-10;
  // G = 1/(z - a): |G(e^{i t})| = 1/|e^{i t} - a|, peak 1/(1 - |a|) at t = 0 (a > 0) or pi (a < 0).
  for (double a : {0.9, 0.3, -0.5, -0.95}) {
    const auto r = hinf_norm_discrete(scalar(a), scalar(1.0), scalar(1.0), scalar(0.0), o);
    ASSERT_TRUE(r.converged);
    EXPECT_NEAR(r.norm * (1 - std::abs(a)), 1.0, 1e-9) << "a = " << a;
    EXPECT_NEAR(r.peak_frequency, a > 0 ? 0.0 : kPi, 1e-6) << "a = " << a;
  }
}

TEST(HinfNormDiscrete, RandomSystemsAgreeWithUnitCircleSweep) {
  std::mt19937 rng(99);
  for (int trial = 0; trial < 4; ++trial) {
    const int n = 3 + trial, m = 1 + trial % 2, p = 2;
    Mat A = adastab::test::random_gaussian(n, n, rng);
    Eigen::EigenSolver<Mat> es(A, false);
    A *= (0.5 + 0.45 * trial / 3.0) / es.eigenvalues().cwiseAbs().maxCoeff();
    const Mat B = adastab::test::random_gaussian(n, m, rng);
    const Mat C = adastab::test::random_gaussian(p, n, rng);
    const Mat D = 0.2 * adastab::test::random_gaussian(p, m, rng);
    const auto r = hinf_norm_discrete(A, B, C, D);
    ASSERT_TRUE(r.converged);
    const auto f = [&](double t) { return sigma_at(A, B, C, D, std::polar(1.0, t)); };
    const double brute = std::max({sweep_max(f, 1e-4, kPi, 8000), f(0.0), f(kPi)});
    EXPECT_NEAR(r.norm / brute, 1.0, 1e-6) << "trial " << trial;
    EXPECT_NEAR(f(r.peak_frequency) / r.norm, 1.0, 1e-10);
  }
}

TEST(HinfNorm, Preconditions) {
  const Mat A = scalar(-1.0), B = scalar(1.0), C = scalar(1.0), D = scalar(0.0);
  // Unstable / marginally stable: the norm is infinite.
  EXPECT_THROW(hinf_norm(scalar(0.5), B, C, D), adastab::NotWellPosedError);
  EXPECT_THROW(hinf_norm(scalar(0.0), B, C, D), adastab::NotWellPosedError);
  Mat osc(2, 2);
  osc << 0, 1, -4, 0;  // undamped oscillator: poles on the imaginary axis
  EXPECT_THROW(hinf_norm(osc, Mat::Ones(2, 1), Mat::Ones(1, 2), D), adastab::NotWellPosedError);
  EXPECT_THROW(hinf_norm_discrete(scalar(1.0), B, C, D), adastab::NotWellPosedError);
  EXPECT_THROW(hinf_norm_discrete(scalar(-1.2), B, C, D), adastab::NotWellPosedError);
  // Sizes.
  EXPECT_THROW(hinf_norm(Mat::Zero(2, 3), Mat::Zero(2, 1), Mat::Zero(1, 3), D), adastab::DimensionError);
  EXPECT_THROW(hinf_norm(Mat(0, 0), Mat(0, 1), Mat(1, 0), D), adastab::DimensionError);
  EXPECT_THROW(hinf_norm(A, Mat::Zero(2, 1), C, D), adastab::DimensionError);
  EXPECT_THROW(hinf_norm(A, B, Mat::Zero(1, 2), D), adastab::DimensionError);
  EXPECT_THROW(hinf_norm(A, B, C, Mat::Zero(2, 1)), adastab::DimensionError);
  // Non-finite data.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(hinf_norm(scalar(nan), B, C, D), adastab::InvalidArgument);
  EXPECT_THROW(hinf_norm(A, scalar(nan), C, D), adastab::InvalidArgument);
  EXPECT_THROW(hinf_norm(A, B, scalar(std::numeric_limits<double>::infinity()), D), adastab::InvalidArgument);
  EXPECT_THROW(hinf_norm_discrete(A * 0.5, B, C, scalar(nan)), adastab::InvalidArgument);
  // Options.
  HinfNormOptions<double> o;
  o.relative_tolerance = 0;
  EXPECT_THROW(hinf_norm(A, B, C, D, o), adastab::InvalidArgument);
  o = {};
  o.max_iterations = 0;
  EXPECT_THROW(hinf_norm(A, B, C, D, o), adastab::InvalidArgument);
  o = {};
  o.imaginary_tolerance = 1.5;
  EXPECT_THROW(hinf_norm(A, B, C, D, o), adastab::InvalidArgument);
  o = {};
  o.stability_tolerance = -1;
  EXPECT_THROW(hinf_norm(A, B, C, D, o), adastab::InvalidArgument);
  try {
    hinf_norm(scalar(0.5), B, C, D);
    FAIL();
  } catch (const adastab::NotWellPosedError& e) {
    EXPECT_EQ(e.argument(), "A");
  }
}

TEST(HinfNorm, IterationCapIsReportedNotThrown) {
  Mat A(2, 2), B(2, 1), C(1, 2);
  A << 0, 1, -9, -0.006;
  B << 0, 9;
  C << 1, 0;
  HinfNormOptions<double> o;
  o.max_iterations = 1;
  o.relative_tolerance = 1e-12;
  const auto r = hinf_norm(A, B, C, scalar(0.0), o);
  if (!r.converged) {
    EXPECT_TRUE(std::isinf(r.upper_bound));
    EXPECT_GT(r.norm, 0.0);
  }
  EXPECT_EQ(r.iterations, 1);
}

}  // namespace
