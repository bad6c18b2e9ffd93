// Batch AR fit and FPE selection against independent oracles (issue 3, items 1, 6, 7).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "adastab/identify/ar_fit.hpp"
#include "identify/ar_test_util.hpp"

using namespace adastab::identify;
using namespace adastab_test_id;

namespace {

Vec sinusoid(Eigen::Index N, double w, double a = 1.0, double phi = 0.3) {
  Vec z(N);
  for (Eigen::Index k = 0; k < N; ++k) z(k) = a * std::sin(w * double(k) + phi);
  return z;
}

}  // namespace

TEST(ArFit, RecoversAr1ToAr4ToStatisticalAccuracy) {
  const Eigen::Index N = 20000;
  const std::vector<Vec> thetas = {
      (Vec(1) << 0.8).finished(),
      theta_from_roots({{0.9, 0.3}, {0.9, -0.3}}),
      theta_from_roots({{0.85, 0.0}, {0.7, 0.5}, {0.7, -0.5}}),
      theta_from_roots({{0.6, 0.6}, {0.6, -0.6}, {-0.5, 0.4}, {-0.5, -0.4}}),
  };
  for (std::size_t i = 0; i < thetas.size(); ++i) {
    const Vec& th = thetas[i];
    const Vec z = ar_process(th, N, 11u + unsigned(i));
    const auto f = fit_ar(z, th.size());
    EXPECT_FALSE(f.rank_deficient);
    EXPECT_EQ(f.equations, N - th.size());
    // Asymptotic std of each coefficient is <= ~1/sqrt(N) * O(1); allow 5/sqrt(N).
    EXPECT_LT((f.theta - th).cwiseAbs().maxCoeff(), 5.0 / std::sqrt(double(N))) << "AR(" << th.size() << ")";
    EXPECT_NEAR(f.sigma2, 1.0, 5.0 * std::sqrt(2.0 / double(N)));
  }
}

TEST(ArFit, AgreesWithReferenceLeastSquaresTo1e9) {
  const Vec th = theta_from_roots({{0.85, 0.0}, {0.7, 0.5}, {0.7, -0.5}});
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Vec z = ar_process(th, 750, seed);
    for (Eigen::Index n = 1; n <= 9; ++n) {
      const auto f = fit_ar(z, n);
      EXPECT_LT(rel_err(f.theta, svd_ls(z, n, n)), 1e-9);
      EXPECT_LT(rel_err(f.theta, normal_ls_ld(z, n, n)), 1e-9);
    }
    const auto g = fit_ar_fpe(z, 9);
    // The selected order is fitted on the common range k = n_max..N-1.
    EXPECT_LT(rel_err(g.theta, svd_ls(z, 9, g.order)), 1e-9);
    EXPECT_EQ(g.equations, 750 - 9);
    // FPE values from an independent residual computation.
    for (Eigen::Index n = 1; n <= 9; ++n) {
      const Vec t = svd_ls(z, 9, n);
      double sse = 0;
      for (Eigen::Index k = 9; k < z.size(); ++k) {
        double r = z(k);
        for (Eigen::Index j = 0; j < n; ++j) r -= t(j) * z(k - 1 - j);
        sse += r * r;
      }
      const double M = 741, s2 = sse / M, fpe = s2 * (M + n) / (M - n);
      EXPECT_NEAR(g.fpe(n - 1), fpe, 1e-9 * fpe);
      EXPECT_NEAR(g.sigma2_per_order(n - 1), s2, 1e-9 * s2);
    }
  }
}

TEST(ArFit, NoiseFreeSinusoidIsAr2WithRootsOnTheUnitCircle) {
  for (double w : {0.05, 0.3, 1.0, 2.5}) {
    const Vec z = sinusoid(400, w);
    const auto f = fit_ar(z, 2);
    EXPECT_NEAR(f.theta(0), 2.0 * std::cos(w), 1e-10) << w;
    EXPECT_NEAR(f.theta(1), -1.0, 1e-10) << w;
    const auto g = fit_ar_fpe(z, 6);
    EXPECT_EQ(g.order, 2) << w;
    EXPECT_EQ(g.status, ArStatus::rank_limited);  // lags 1..3 of a sinusoid are dependent
    EXPECT_EQ(g.max_valid_order, 2);
    EXPECT_NEAR(g.theta(0), 2.0 * std::cos(w), 1e-10);
    EXPECT_NEAR(g.theta(1), -1.0, 1e-10);
    EXPECT_NEAR(g.spectral_radius, 1.0, 1e-10);
  }
}

TEST(ArFit, FpePicksTrueOrderOfNoiseFreeAr2Ar3Ar4) {
  // Exact AR(n) series (no innovations, roots on the unit circle so nothing decays away).
  const std::vector<std::vector<std::complex<double>>> roots = {
      {std::polar(1.0, 0.4), std::polar(1.0, -0.4)},
      {1.0, std::polar(1.0, 0.7), std::polar(1.0, -0.7)},
      {std::polar(1.0, 0.3), std::polar(1.0, -0.3), std::polar(1.0, 1.1), std::polar(1.0, -1.1)}};
  for (const auto& r : roots) {
    const Vec th = theta_from_roots(r);
    const Eigen::Index n = th.size();
    Vec z(600);
    for (Eigen::Index k = 0; k < n; ++k) z(k) = std::cos(0.9 * double(k)) + 0.5 * double(k == 1);
    for (Eigen::Index k = n; k < z.size(); ++k) z(k) = th.dot(z.segment(k - n, n).reverse());
    const auto g = fit_ar_fpe(z, 8);
    EXPECT_EQ(g.order, n);
    EXPECT_LT((g.theta - th).cwiseAbs().maxCoeff(), 1e-8);
  }
}

TEST(ArFit, FpePicksTrueOrderOfDrivenAr2AndAr3Series) {
  // FPE is AIC-like: on a driven AR(n) it never underfits a long series and
  // overfits with probability ~0.16 per extra order. Check both properties
  // over 40 independent series rather than on one lucky seed.
  const std::vector<Vec> thetas = {theta_from_roots({{0.9, 0.3}, {0.9, -0.3}}),
                                   theta_from_roots({{0.85, 0.0}, {0.7, 0.5}, {0.7, -0.5}})};
  for (const Vec& th : thetas) {
    int exact = 0;
    for (unsigned seed = 100; seed < 140; ++seed) {
      const auto g = fit_ar_fpe(ar_process(th, 5000, seed), th.size() + 1);
      EXPECT_GE(g.order, th.size()) << seed;
      exact += g.order == th.size();
    }
    EXPECT_GE(exact, 28) << "AR(" << th.size() << ") chosen " << exact << "/40";
  }
}

TEST(ArFit, FpePicksLowOrderForWhiteNoise) {
  int low = 0;
  for (unsigned seed = 200; seed < 240; ++seed) {
    const auto g = fit_ar_fpe(white_noise(2000, seed), 9);
    low += g.order <= 2;
    EXPECT_LT(g.theta.cwiseAbs().maxCoeff(), 0.15);
  }
  EXPECT_GE(low, 30);
}

TEST(ArFit, TiesGoToTheLowestOrder) {
  // Constant window: every order fits exactly (FPE 0); lags 1,2 are identical.
  const Vec z = Vec::Constant(50, 3.0);
  const auto g = fit_ar_fpe(z, 4);
  EXPECT_EQ(g.order, 1);
  EXPECT_EQ(g.status, ArStatus::rank_limited);
  EXPECT_EQ(g.max_valid_order, 1);
  EXPECT_DOUBLE_EQ(g.theta(0), 1.0);
  EXPECT_LT(g.sigma2, 1e-28);  // exact fit up to rounding
  EXPECT_DOUBLE_EQ(g.spectral_radius, 1.0);
  EXPECT_TRUE(std::isinf(g.fpe(1)));
}

// ---- bad input (item 6) -----------------------------------------------------

TEST(ArFitBadInput, WindowShorterThanOrderPlusOneThrows) {
  const Vec z = Vec::Ones(3);
  try {
    fit_ar(z, 3);
    FAIL();
  } catch (const adastab::InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "z");
  }
  EXPECT_NO_THROW(fit_ar(Vec::LinSpaced(4, 1, 4), 3));  // exactly order + 1: 1 equation
  const auto f = fit_ar(Vec::LinSpaced(4, 1, 4), 3);  // underdetermined -> minimum norm
  EXPECT_TRUE(f.rank_deficient);
  EXPECT_TRUE(f.theta.allFinite());
  EXPECT_THROW(fit_ar_fpe(Vec::Ones(6), 3), adastab::InvalidArgument);  // needs 2*3+1
}

TEST(ArFitBadInput, OrderOrNmaxBelowOneThrows) {
  const Vec z = white_noise(50, 1);
  try {
    fit_ar_fpe(z, 0);
    FAIL();
  } catch (const adastab::InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "n_max");
  }
  try {
    fit_ar(z, 0);
    FAIL();
  } catch (const adastab::InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "order");
  }
}

TEST(ArFitBadInput, NonFiniteSampleThrows) {
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    Vec z = white_noise(50, 2);
    z(17) = bad;
    try {
      fit_ar_fpe(z, 3);
      FAIL();
    } catch (const adastab::InvalidArgument& e) {
      EXPECT_EQ(e.argument(), "z");
    }
    EXPECT_THROW(fit_ar(z, 2), adastab::InvalidArgument);
  }
  EXPECT_THROW(fit_ar(Mat::Ones(3, 3), 1), adastab::DimensionError);
}

TEST(ArFitBadInput, ZeroWindowGivesZeroModel) {
  const Vec z = Vec::Zero(40);
  const auto g = fit_ar_fpe(z, 3);
  EXPECT_EQ(g.status, ArStatus::zero_model);
  EXPECT_EQ(g.order, 1);
  EXPECT_EQ(g.theta(0), 0.0);
  EXPECT_EQ(g.sigma2, 0.0);
  EXPECT_EQ(g.spectral_radius, 0.0);
  const auto f = fit_ar(z, 2);
  EXPECT_TRUE(f.rank_deficient);
  EXPECT_EQ(f.rank, 0);
  EXPECT_TRUE(f.theta.isZero(0));
  // Zero regressors with a non-zero newest sample: still the zero model, finite sigma2.
  Vec z2 = Vec::Zero(40);
  z2(39) = 2.0;
  const auto g2 = fit_ar_fpe(z2, 3);
  EXPECT_EQ(g2.status, ArStatus::zero_model);
  EXPECT_DOUBLE_EQ(g2.sigma2, 4.0 / 37.0);
}

TEST(ArFitBadInput, ExtremeMagnitudesAreScaleInvariant) {
  const Vec th = theta_from_roots({{0.9, 0.3}, {0.9, -0.3}});
  const Vec z = ar_process(th, 1000, 5);
  const auto ref = fit_ar_fpe(z, 5);
  for (double s : {1e150, 1e-150, 1e300, 1e-300, 1e-310}) {
    const Vec zs = z * s;
    const auto g = fit_ar_fpe(zs, 5);
    EXPECT_EQ(g.order, ref.order) << s;
    EXPECT_LT(rel_err(g.theta, ref.theta), 1e-6) << s;  // 1e-310 is subnormal: ~1e-9 relative input error
    EXPECT_TRUE(g.theta.allFinite());
    EXPECT_FALSE(std::isnan(g.sigma2));
    if (s == 1e150 || s == 1e-150) {
      EXPECT_NEAR(g.sigma2 / (s * s), ref.sigma2, 1e-9 * ref.sigma2);
    }
    const auto f = fit_ar(zs, 2);
    EXPECT_TRUE(f.theta.allFinite());
  }
}

TEST(ArFit, UnstableModelIsAValidResult) {
  Vec z(100);
  for (Eigen::Index k = 0; k < 100; ++k) z(k) = std::pow(1.05, double(k));
  const auto g = fit_ar_fpe(z, 3);
  EXPECT_EQ(g.order, 1);
  EXPECT_NEAR(g.theta(0), 1.05, 1e-12);
  EXPECT_NEAR(g.spectral_radius, 1.05, 1e-12);
}

TEST(ArFit, FloatSmokeAndLongDoubleCompile) {
  const Vec z = ar_process((Vec(2) << 1.2, -0.5).finished(), 3000, 9);
  const auto gf = fit_ar_fpe(z.cast<float>().eval(), 4);
  EXPECT_GE(gf.order, 2);
  EXPECT_NEAR(gf.theta(0), 1.2f, 0.1f);
  const auto gl = fit_ar_fpe(z.cast<long double>().eval(), 4);
  const auto gd = fit_ar_fpe(z, 4);
  EXPECT_EQ(gl.order, gd.order);
  EXPECT_LT(double((gl.theta.cast<double>() - gd.theta).norm()), 1e-9);
}
