// Companion realisation and continuous generator (item 2); parametric models
// of Algorithm 3.2 (item 5): moving load (Eqs. (5.82)-(5.90),
// docs/interpretations.md#moving-load-model) and sinusoid, checked against the closed-form force.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <unsupported/Eigen/MatrixFunctions>

#include "adastab/identify/companion.hpp"
#include "adastab/identify/parametric.hpp"
#include "identify/ar_test_util.hpp"

using namespace adastab::identify;
using namespace adastab_test_id;

TEST(Companion, MatchesEq318) {
  const Eigen::Vector3d th(0.5, -0.2, 0.1);
  const Mat A = companion_matrix(th);
  Mat ref(3, 3);
  ref << 0.5, -0.2, 0.1, 1, 0, 0, 0, 1, 0;
  EXPECT_EQ((A - ref).norm(), 0.0);
  EXPECT_EQ((companion_output<double>(3) - Eigen::RowVector3d(1, 0, 0)).norm(), 0.0);
  const Vec z = Vec::LinSpaced(6, 1, 6);
  EXPECT_EQ((companion_state(z, 3) - Eigen::Vector3d(6, 5, 4)).norm(), 0.0);
  // x(k+1) = A x(k) reproduces the AR recursion (3.10).
  const Vec x = companion_state(z, 3);
  EXPECT_DOUBLE_EQ((A * x)(0), th.dot(x));
  EXPECT_EQ((A * x).tail(2), x.head(2));
  EXPECT_THROW(companion_matrix(Vec()), adastab::DimensionError);
  EXPECT_THROW(companion_state(z, 7), adastab::InvalidArgument);
}

TEST(Companion, SpectralRadiusAgreesWithEigenSolver) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  CompanionSpectralRadius<double> sr(9);
  for (int t = 0; t < 200; ++t) {
    const Eigen::Index n = 1 + t % 9;
    Vec th(n);
    for (Eigen::Index i = 0; i < n; ++i) th(i) = u(rng);
    const Mat A = companion_matrix(th);
    const double ref = Eigen::EigenSolver<Mat>(A, false).eigenvalues().cwiseAbs().maxCoeff();
    bool exact = false;
    EXPECT_NEAR(sr(th, &exact), ref, 1e-10 * std::max(1.0, ref)) << n;
    EXPECT_TRUE(exact);
    EXPECT_NEAR(ar_spectral_radius(th), ref, 1e-10 * std::max(1.0, ref));
  }
  EXPECT_NEAR(ar_spectral_radius(theta_from_roots({std::polar(0.95, 0.4), std::polar(0.95, -0.4), 1.2})), 1.2,
              1e-12);
}

TEST(Companion, ContinuousGeneratorInvertsExpm) {
  const double h = 0.01;
  const Vec th = theta_from_roots({std::polar(0.99, 0.2), std::polar(0.99, -0.2), 0.9});
  const Mat A = companion_matrix(th);
  const Mat F = continuous_generator(A, h);
  EXPECT_LT((Mat(F * h).exp() - A).norm(), 1e-12 * A.norm());
  // Eigenvalues of F are log(lambda)/h.
  const auto ev = Eigen::EigenSolver<Mat>(F, false).eigenvalues();
  double re_max = -1e300;
  for (Eigen::Index i = 0; i < ev.size(); ++i) re_max = std::max(re_max, ev(i).real());
  EXPECT_NEAR(re_max, std::log(0.99) / h, 1e-8);
  // A negative real root or a zero root: no real principal logarithm.
  EXPECT_THROW(continuous_generator(companion_matrix(Eigen::Vector2d(0.0, 0.25)), h), adastab::NotWellPosedError);
  EXPECT_THROW(continuous_generator(companion_matrix(Eigen::Vector2d(0.5, 0.0)), h), adastab::NotWellPosedError);
  EXPECT_THROW(continuous_generator(A, 0.0), adastab::InvalidArgument);
}

namespace {
// Eq. (5.84) evaluated directly, p(t) = p_i + v_i (t - t_i).
Vec force_584(double p, double L, double mu, double P, Eigen::Index n) {
  Vec f(n);
  for (Eigen::Index l = 1; l <= n; ++l) f(l - 1) = -(P / mu) * std::sin(double(l) * EIGEN_PI * p / L);
  return f;
}
}  // namespace

TEST(MovingLoad, ReproducesEq584BetweenSamples) {
  const double L = 120, mu = 1.38e3, P = -5000 * 9.81;
  const Eigen::Index n = 5;
  MovingLoadModel<double> modal(n, L, mu, P, MovingLoadModel<double>::Output::modal);
  MovingLoadModel<double> full(n, L, mu, P);
  const double h = 0.02;
  for (double v : {5.0, 17.49, 30.0}) {
    for (double p : {0.0, 13.7, 60.0, 119.0}) {
      const auto r = modal.realisation(Eigen::Vector2d(p, v));
      const auto rf = full.realisation(Eigen::Vector2d(p, v));
      EXPECT_EQ(r.domain, TimeDomain::continuous);
      // Corrected Eq. (5.89): lower-left block -(pi v / L)^2 H^2.
      EXPECT_EQ(r.A_z.topLeftCorner(n, n).norm(), 0.0);
      EXPECT_EQ((r.A_z.topRightCorner(n, n) - Mat::Identity(n, n)).norm(), 0.0);
      EXPECT_EQ(r.A_z.bottomRightCorner(n, n).norm(), 0.0);
      EXPECT_NEAR(r.A_z(2 * n - 1, n - 1), -std::pow(EIGEN_PI * v / L, 2) * double(n * n), 1e-13);
      for (double tau : {0.0, 0.25 * h, 0.5 * h, 0.9 * h, h}) {
        const Vec F = r.C_z * (Mat(r.A_z * tau).exp() * r.x_z0);
        const Vec ref = force_584(p + v * tau, L, mu, P, n);
        EXPECT_LT((F - ref).norm(), 1e-12 * ref.norm() + 1e-12) << v << " " << p << " " << tau;
        // Full output: the forcing vector of Eq. (5.77), zeros on the displacement rows.
        const Vec Ff = rf.C_z * (Mat(rf.A_z * tau).exp() * rf.x_z0);
        EXPECT_EQ(Ff.head(n).norm(), 0.0);
        EXPECT_LT((Ff.tail(n) - ref).norm(), 1e-12 * ref.norm() + 1e-12);
      }
    }
  }
}

TEST(MovingLoad, ZeroForceOffTheBeam) {
  MovingLoadModel<double> m(5, 120, 1.38e3, -5000 * 9.81);
  for (double p : {120.0, 150.0, -1.0}) {
    const auto r = m.realisation(Eigen::Vector2d(p, 10.0));
    EXPECT_EQ(r.x_z0.norm(), 0.0) << p;
    EXPECT_EQ(m.modal_force(p).norm(), 0.0);
  }
  EXPECT_GT(m.realisation(Eigen::Vector2d(119.9, 10.0)).x_z0.norm(), 0.0);
}

TEST(MovingLoad, BadInput) {
  MovingLoadModel<double> m(5, 120, 1.38e3, -5000 * 9.81);
  EXPECT_THROW(m.realisation(Eigen::Vector3d(1, 2, 3)), adastab::DimensionError);
  try {
    m.realisation(Eigen::Vector2d(std::nan(""), 1.0));
    FAIL();
  } catch (const adastab::InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "gamma");
  }
  EXPECT_THROW(MovingLoadModel<double>(0, 120, 1, 1), adastab::InvalidArgument);
  EXPECT_THROW(MovingLoadModel<double>(5, -120, 1, 1), adastab::InvalidArgument);
  EXPECT_THROW(MovingLoadModel<double>(5, 120, 0, 1), adastab::InvalidArgument);
  // Preallocated outputs of the wrong size are rejected.
  Mat A(10, 10), C(10, 9);
  Vec x(10);
  EXPECT_THROW(m.realise(Eigen::Vector2d(1, 1), A, C, x), adastab::DimensionError);
}

TEST(Sinusoid, ContinuousAndDiscreteReproduceTheSignal) {
  const double w = 7.3, a = 2.5, phi = 0.8, h = 0.01;
  const Eigen::Vector3d gamma(w, a, phi);
  const auto c = SinusoidModel<double>().realisation(gamma);
  EXPECT_EQ(c.domain, TimeDomain::continuous);
  for (double tau : {0.0, 0.003, 0.01, 0.37}) {
    const double zt = (c.C_z * (Mat(c.A_z * tau).exp() * c.x_z0))(0);
    EXPECT_NEAR(zt, a * std::sin(w * tau + phi), 1e-12) << tau;
  }
  const auto d = SinusoidModel<double>(h).realisation(gamma);
  EXPECT_EQ(d.domain, TimeDomain::discrete);
  Vec x = d.x_z0;
  for (int k = 0; k < 1000; ++k) {
    EXPECT_NEAR((d.C_z * x)(0), a * std::sin(w * h * k + phi), 1e-11) << k;
    x = d.A_z * x;
  }
  // The discrete rotation is expm of the continuous generator in the scaled state.
  EXPECT_NEAR(ar_spectral_radius(Eigen::Vector2d(2 * std::cos(w * h), -1.0)), 1.0, 1e-12);
  EXPECT_THROW(SinusoidModel<double>(0.0), adastab::InvalidArgument);
  EXPECT_THROW(SinusoidModel<double>().realisation(Eigen::Vector2d(1, 1)), adastab::DimensionError);
}

TEST(Parametric, FloatSmoke) {
  MovingLoadModel<float> m(3, 120.f, 1.38e3f, -5000.f);
  const auto r = m.realisation(Eigen::Vector2f(10.f, 5.f));
  EXPECT_TRUE(r.x_z0.allFinite());
  SinusoidModel<long double> s;
  (void)s.realisation(Eigen::Matrix<long double, 3, 1>(1, 1, 0));
  EXPECT_NEAR(ar_spectral_radius(Eigen::Vector2f(1.0f, -0.5f)), std::sqrt(0.5f), 1e-5f);
}
