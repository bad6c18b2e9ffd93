// Infinite-horizon AR-LQR with alpha shift (Sec. 3.3, Algorithm 3.4):
// structured vs naive (augmented DARE of order n + n_z), closed forms, the
// alpha shift, fallbacks, preconditions and the allocation-free update.

// Allocation counting: support/allocation_counter.hpp (every heap allocation of
// the process, the compiled library included).

#include "adastab/control/ar_lqr_infinite.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <complex>
#include <iostream>
#include <random>
#include <vector>

#include "support/allocation_counter.hpp"
#include "support/random_systems.hpp"
#include "control/ar_lqr_test_support.hpp"

namespace {
using adastab::FallbackReason;
using adastab::control::AlphaPolicy;
using adastab::control::ArLqrInfinite;
using adastab::control::ArLqrInfiniteOptions;
using adastab::control::ArLqrPath;
using adastab::control::DiscretePlant;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using Opts = ArLqrInfiniteOptions<double>;
using adastab::test::random_plant;
using adastab::test::ArSignal;
using adastab::test::id_opts;
using adastab::test::rel;
using Ctrl = ArLqrInfinite<double>;


struct Case {
  Eigen::Index dof, m, nd, n_max;
  std::vector<std::complex<double>> poles;
  double noise;
  AlphaPolicy policy;
  bool unstable;
  const char* label;
};

// Structured and naive controllers fed the same samples must agree. The
// naive controller solves its augmented DARE only after the identifier is
// ready, so steps = S_min + compare.
void compare_paths(const Case& c, unsigned seed, int compare) {
  std::mt19937 rng(seed);
  const auto plant = random_plant(c.dof, c.m, c.nd, 0.05, rng);
  const Eigen::Index n = plant.states();
  const Eigen::Index smin = 2 * c.n_max + 12;
  Opts o;
  o.identifier = {id_opts(c.n_max, smin, 4 * c.n_max + 40)};
  o.alpha_policy = c.policy;
  o.alpha_min = 0.7;
  Opts on = o;
  on.path = ArLqrPath::Naive;
  const Mat Q = Mat::Identity(n, n), R = Mat::Identity(c.m, c.m);
  Ctrl s(plant, Q, R, o), v(plant, Q, R, on);
  std::vector<ArSignal> sig;
  for (Eigen::Index j = 0; j < c.nd; ++j) sig.emplace_back(c.poles, c.noise);
  Vec x(n), z(c.nd);
  int compared = 0, shifted = 0;
  double worst = 0;
  std::vector<int> orders;
  for (int k = 0; k < smin + compare - 1; ++k) {
    for (Eigen::Index j = 0; j < c.nd; ++j) z(j) = sig[static_cast<std::size_t>(j)].next(rng);
    x = adastab::test::random_gaussian<double>(n, 1, rng);
    const Vec us = s.update({0.05 * k, x, z});
    const Vec un = v.update({0.05 * k, x, z});
    const auto& ds = s.diagnostics();
    const auto& dn = v.diagnostics();
    if (ds.fallback_reason == FallbackReason::IdentificationNotReady) {
      ASSERT_EQ(dn.fallback_reason, FallbackReason::IdentificationNotReady);
      EXPECT_LE(rel(us, un), 1e-12);
      continue;
    }
    ASSERT_FALSE(ds.fallback_active) << c.label << " " << to_string(ds.fallback_reason) << " " << ds.phase;
    ASSERT_FALSE(dn.fallback_active) << c.label << " " << to_string(dn.fallback_reason) << " " << dn.phase;
    ASSERT_EQ(ds.ar_order, dn.ar_order);
    ASSERT_EQ(ds.alpha, dn.alpha);
    if (ds.alpha < 1) ++shifted;
    orders.push_back(ds.ar_order);
    const Eigen::Index nz = ds.ar_order;
    const double eu = rel(us, un);
    const double ex = rel(ds.state_gain, dn.state_gain);
    const double ez = rel(ds.disturbance_gain.leftCols(nz), dn.disturbance_gain.leftCols(nz));
    worst = std::max({worst, eu, ex, ez});
    EXPECT_LE(eu, 1e-9) << c.label << " step " << k;
    EXPECT_LE(ex, 1e-9) << c.label << " step " << k;
    EXPECT_LE(ez, 1e-9) << c.label << " step " << k << " nz " << nz;
    ++compared;
  }
  EXPECT_EQ(compared, compare);
  if (c.unstable) { EXPECT_EQ(shifted, compare) << c.label << ": the AR model should be unstable"; }
  else { EXPECT_EQ(shifted, 0) << c.label; }
  std::cout << "[ " << c.label << " ] n=" << n << " m=" << c.m << " nd=" << c.nd << " orders=";
  for (int q : orders) std::cout << q << " ";
  std::cout << "alpha=" << s.diagnostics().alpha << " rho=" << s.diagnostics().disturbance_model_radius
            << " worst rel diff=" << worst << "\n";
}

const std::vector<std::complex<double>> kStable3 = {{0.95, 0.0}, std::polar(0.97, 0.3)};
const std::vector<std::complex<double>> kUnstable3 = {{0.9, 0.0}, std::polar(1.03, 0.4)};
const std::vector<std::complex<double>> kStable9 = {{0.9, 0.0},          std::polar(0.98, 0.2),
                                                    std::polar(0.97, 0.5), std::polar(0.95, 0.9),
                                                    std::polar(0.96, 1.4)};
const std::vector<std::complex<double>> kUnstable9 = {{0.9, 0.0},          std::polar(0.98, 0.2),
                                                      std::polar(1.02, 0.5), std::polar(0.95, 0.9),
                                                      std::polar(0.96, 1.4)};

TEST(ArLqrInfinite, StructuredMatchesNaiveSmall) {
  compare_paths({2, 1, 1, 3, kStable3, 0.01, AlphaPolicy::Cached, false, "n4 stable cached"}, 1, 10);
  compare_paths({2, 1, 1, 3, kStable3, 0.01, AlphaPolicy::Exact, false, "n4 stable exact"}, 2, 10);
  compare_paths({2, 1, 1, 3, kUnstable3, 0.01, AlphaPolicy::Cached, true, "n4 unstable cached"}, 3, 10);
  compare_paths({2, 1, 1, 3, kUnstable3, 0.01, AlphaPolicy::Exact, true, "n4 unstable exact"}, 4, 10);
}

TEST(ArLqrInfinite, StructuredMatchesNaiveMultiChannel) {
  compare_paths({5, 2, 2, 4, kStable3, 0.02, AlphaPolicy::Cached, false, "n10 m2 nd2 stable"}, 5, 6);
  compare_paths({5, 2, 2, 4, kUnstable3, 0.02, AlphaPolicy::Cached, true, "n10 m2 nd2 unstable"}, 6, 6);
  compare_paths({9, 3, 3, 3, kUnstable3, 0.02, AlphaPolicy::Exact, true, "n18 m3 nd3 unstable exact"}, 7, 4);
}

TEST(ArLqrInfinite, StructuredMatchesNaiveBuildingSize) {
  compare_paths({30, 20, 1, 9, kStable9, 1e-3, AlphaPolicy::Cached, false, "n60 m20 nz9 stable"}, 8, 3);
  compare_paths({30, 20, 1, 9, kUnstable9, 1e-3, AlphaPolicy::Cached, true, "n60 m20 nz9 unstable"}, 9, 3);
  compare_paths({20, 8, 1, 6, kUnstable3, 1e-2, AlphaPolicy::Exact, true, "n40 m8 nz<=6 unstable exact"}, 10, 3);
}

// Scalar plant x+ = a x + b u + e z, disturbance z+ = f z (AR(1), noise-free).
struct ScalarCase {
  double a, b, e, f, q, r;
};

// Closed form of the infinite-horizon gains with shift alpha: the scalar DARE
// for (alpha a, alpha b) and the scalar Stein equation for P12.
void scalar_closed_form(const ScalarCase& c, double alpha, double& kx, double& kz) {
  const double A = alpha * c.a, B = alpha * c.b;
  // B^2 p^2 + (r (1 - A^2) - q B^2) p - q r = 0, positive root.
  const double bq = c.r * (1 - A * A) - c.q * B * B;
  const double p = (-bq + std::sqrt(bq * bq + 4 * B * B * c.q * c.r)) / (2 * B * B);
  const double g = c.r + B * B * p;
  kx = alpha * alpha * c.b * p * c.a / g;
  const double acl = c.a - c.b * kx;
  // P12 = alpha^2 acl (p e + P12 f)  =>  P12 = alpha^2 acl p e / (1 - alpha^2 acl f)
  const double p12 = alpha * alpha * acl * p * c.e / (1 - alpha * alpha * acl * c.f);
  kz = alpha * alpha * c.b * (p * c.e + p12 * c.f) / g;
}

DiscretePlant<double> scalar_plant(const ScalarCase& c) {
  DiscretePlant<double> p;
  p.Ad = Mat::Constant(1, 1, c.a);
  p.Bd = Mat::Constant(1, 1, c.b);
  p.Bzd = Mat::Constant(1, 1, c.e);
  return p;
}

void run_scalar(const ScalarCase& c, AlphaPolicy policy, ArLqrPath path) {
  Opts o;
  o.identifier = {id_opts(1, 3, 12)};
  o.alpha_policy = policy;
  o.path = path;
  Ctrl ctl(scalar_plant(c), Mat::Constant(1, 1, c.q), Mat::Constant(1, 1, c.r), o);
  double z = 1.0;
  Vec x(1), zz(1);
  x << 0.3;
  for (int k = 0; k < 8; ++k) {
    zz << z;
    const Vec u = ctl.update({0.1 * k, x, zz});
    const auto& d = ctl.diagnostics();
    if (k < 2) {
      EXPECT_EQ(d.fallback_reason, FallbackReason::IdentificationNotReady);
      double kx, kz;
      scalar_closed_form(c, 1.0, kx, kz);
      EXPECT_NEAR(u(0), -kx * x(0), 1e-12);
    } else {
      ASSERT_FALSE(d.fallback_active) << d.phase;
      EXPECT_EQ(d.ar_order, 1);
      EXPECT_NEAR(d.ar_coefficients(0), c.f, 1e-12);
      const double rho = std::abs(c.f);
      EXPECT_NEAR(d.disturbance_model_radius, rho, 1e-14);
      double alpha = 1.0;
      if (rho >= 0.99) {
        const double exact = 0.99 / rho;
        if (policy == AlphaPolicy::Exact) {
          EXPECT_DOUBLE_EQ(d.alpha, exact);  // alpha = beta / rho, Algorithm 3.4 step 7
        } else {
          EXPECT_LE(d.alpha, exact);  // rounded down onto the grid
          // The grid's guarantee: the discount gap 1 - alpha is within the
          // factor alpha_grid_growth (1.1) of the exact one.
          EXPECT_LE(1.0 - d.alpha, 1.1 * (1.0 - exact) * (1 + 1e-12));
        }
        alpha = d.alpha;
      } else {
        EXPECT_EQ(d.alpha, 1.0);
      }
      double kx, kz;
      scalar_closed_form(c, alpha, kx, kz);
      EXPECT_NEAR(d.state_gain(0, 0), kx, 1e-10 * std::abs(kx));
      EXPECT_NEAR(d.disturbance_gain(0, 0), kz, 1e-10 * std::abs(kz));
      EXPECT_NEAR(u(0), -kx * x(0) - kz * z, 1e-10 * (std::abs(kx * x(0)) + std::abs(kz * z)));
    }
    z *= c.f;
    x(0) = 0.5 * x(0) + 0.1;
  }
}

TEST(ArLqrInfinite, ScalarStableAr1MatchesClosedFormFeedforward) {
  const ScalarCase c{0.95, 0.5, 0.8, 0.7, 1.0, 0.1};
  run_scalar(c, AlphaPolicy::Cached, ArLqrPath::Structured);
  run_scalar(c, AlphaPolicy::Cached, ArLqrPath::Naive);
  const ScalarCase c2{1.2, 1.0, -0.3, -0.6, 2.0, 0.5};  // unstable plant, negative f
  run_scalar(c2, AlphaPolicy::Exact, ArLqrPath::Structured);
}

TEST(ArLqrInfinite, UnstableAr1ShiftsAlphaToBetaOverRho) {
  const ScalarCase c{0.9, 1.0, 1.0, 1.1, 1.0, 0.2};
  run_scalar(c, AlphaPolicy::Exact, ArLqrPath::Structured);
  run_scalar(c, AlphaPolicy::Exact, ArLqrPath::Naive);
  run_scalar(c, AlphaPolicy::Cached, ArLqrPath::Structured);
  const ScalarCase c1{0.9, 1.0, 1.0, 1.0, 1.0, 0.2};  // rho = 1 exactly (docs/interpretations.md#alpha-shift-threshold)
  run_scalar(c1, AlphaPolicy::Exact, ArLqrPath::Structured);
  const ScalarCase c2{0.9, 1.0, 1.0, 0.995, 1.0, 0.2};  // beta <= rho < 1 still shifts
  run_scalar(c2, AlphaPolicy::Exact, ArLqrPath::Structured);
}

// Noise-free sinusoid: AR(2) identifies it exactly (rho = 1, alpha = beta);
// the AR-LQR must beat the plain LQR on the quadratic cost.
TEST(ArLqrInfinite, SinusoidalDisturbanceBeatsPlainLqr) {
  std::mt19937 rng(21);
  const double h = 0.05;
  auto sys = adastab::test::mechanical_system<double>(2, 1, rng);
  Mat Bz = Mat::Zero(4, 1);
  Bz.bottomRows(2) = adastab::test::random_gaussian<double>(2, 1, rng);
  const auto plant = DiscretePlant<double>::from_continuous(sys.A, sys.B, Bz, h);
  const Mat Q = Mat::Identity(4, 4), R = 0.1 * Mat::Identity(1, 1);
  Opts o;
  o.identifier = {id_opts(4, 20, 60)};
  Ctrl ctl(plant, Q, R, o);
  const Mat K = ctl.plant_gain();
  Vec xa = Vec::Zero(4), xl = Vec::Zero(4), z(1);
  double Ja = 0, Jl = 0;
  const double w = 1.7;
  for (int k = 0; k < 3000; ++k) {
    z << std::sin(w * h * k) + 0.5 * std::cos(0.4 * w * h * k);
    const Vec ua = ctl.update({h * k, xa, z});
    const Vec ul = -K * xl;
    Ja += xa.dot(Q * xa) + ua.dot(R * ua);
    Jl += xl.dot(Q * xl) + ul.dot(R * ul);
    xa = plant.Ad * xa + plant.Bd * ua + plant.Bzd * z;
    xl = plant.Ad * xl + plant.Bd * ul + plant.Bzd * z;
  }
  EXPECT_FALSE(ctl.diagnostics().fallback_active);
  EXPECT_EQ(ctl.diagnostics().ar_order, 4);
  EXPECT_LT(ctl.diagnostics().alpha, 1.0);
  std::cout << "cost AR-LQR " << Ja << " plain LQR " << Jl << " ratio " << Ja / Jl << "\n";
  EXPECT_LT(Ja, 0.95 * Jl);
}

TEST(ArLqrInfinite, AllocationCounterSeesEigenStorage) {
  ADASTAB_REQUIRE_ALLOCATION_COUNTER();
  adastab::test::AllocationScope scope;
  Eigen::MatrixXd big(50, 50);
  big.setOnes();
  EXPECT_GT(scope.allocations(), 0);
  EXPECT_EQ(big.sum(), 2500.0);
}

// Every update allocation-free (Cached policy, structured path): readiness,
// order changes, alpha changes, cache misses, non-finite samples.
TEST(ArLqrInfinite, UpdateDoesNotAllocate) {
  std::mt19937 rng(31);
  const auto plant = random_plant(5, 2, 2, 0.05, rng);
  Opts o;
  o.identifier = {id_opts(4, 12, 50)};
  o.alpha_min = 0.7;
  Ctrl ctl(plant, Mat::Identity(10, 10), Mat::Identity(2, 2), o);
  std::normal_distribution<double> g(0.0, 1.0);
  Vec x(10), z(2);
  std::vector<int> orders;
  std::vector<double> alphas;
  long long miss = 0, nonfinite = 0, notready = 0;
  long long allocations = 0;
  for (int k = 0; k < 4000; ++k) {
    for (int j = 0; j < 2; ++j) {
      const double t = 0.05 * k;
      double v;
      if (k < 600) v = std::sin(1.3 * t + j) + 0.01 * g(rng);
      else if (k < 1200) v = std::pow(1.01, k - 600) * std::sin(0.7 * t) + 0.01 * g(rng);
      else if (k < 1800) v = g(rng);
      else if (k < 1900) v = std::pow(1.6, k - 1800) * (1 + 0.01 * g(rng));
      else if (k < 2800) v = std::pow(0.9, k % 50) + 0.05 * g(rng);
      else if (k < 3400) v = 2.0;
      else v = std::sin(0.2 * t) * std::pow(1.002, k - 3400) + 0.001 * g(rng);
      z(j) = v;
    }
    if (k == 2500 || k == 2501) z(0) = std::numeric_limits<double>::quiet_NaN();
    if (k == 2502) z(1) = std::numeric_limits<double>::infinity();
    x = adastab::test::random_gaussian<double>(10, 1, rng);
    {
      adastab::test::AllocationScope scope;
      const Vec& u = ctl.update({0.05 * k, x, z});
      allocations += scope.allocations();
      ASSERT_TRUE(u.allFinite());
    }
    const auto& d = ctl.diagnostics();
    if (d.fallback_reason == FallbackReason::AlphaBelowMinimum) ++miss;  // cache misses
    if (d.fallback_reason == FallbackReason::NonFiniteDisturbance) ++nonfinite;
    if (d.fallback_reason == FallbackReason::IdentificationNotReady) ++notready;
    if (!d.fallback_active) {
      if (std::find(orders.begin(), orders.end(), d.ar_order) == orders.end()) orders.push_back(d.ar_order);
      if (std::find(alphas.begin(), alphas.end(), d.alpha) == alphas.end()) alphas.push_back(d.alpha);
    }
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(miss, 0);
  EXPECT_EQ(nonfinite, 3);
  // S_min - 1 = 11 at the start, and after the last non-finite sample the
  // window (capacity 50 + n_max 4) is refilled before a model is used.
  EXPECT_EQ(notready, 11 + 54);
  EXPECT_GE(orders.size(), 4u);
  EXPECT_GE(alphas.size(), 4u);
  std::cout << "orders " << orders.size() << " alphas " << alphas.size() << " cache misses " << miss
            << " worst update " << ctl.diagnostics().worst_update_seconds * 1e6 << " us\n";
  // Recovered at the end.
  EXPECT_FALSE(ctl.diagnostics().fallback_active);
}

TEST(ArLqrInfinite, ExactPolicyIsAllocationFreeForStableModels) {
  std::mt19937 rng(32);
  const auto plant = random_plant(3, 1, 1, 0.05, rng);
  Opts o;
  o.identifier = {id_opts(3, 40, 200)};  // long window: no spurious unstable roots
  o.alpha_policy = AlphaPolicy::Exact;
  Ctrl ctl(plant, Mat::Identity(6, 6), Mat::Identity(1, 1), o);
  ArSignal sig({{0.8, 0.0}, std::polar(0.85, 0.3)}, 0.05);  // rho well below beta
  Vec x(6), z(1);
  long long allocations = 0;
  for (int k = 0; k < 2000; ++k) {
    z << sig.next(rng);
    x = adastab::test::random_gaussian<double>(6, 1, rng);
    adastab::test::AllocationScope scope;
    ctl.update({0.05 * k, x, z});
    allocations += scope.allocations();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(ctl.update_solves(), 0);
  EXPECT_EQ(ctl.diagnostics().alpha, 1.0);
}

TEST(ArLqrInfinite, NonFiniteSamplesNeverGiveNaNAndRecover) {
  std::mt19937 rng(41);
  const auto plant = random_plant(2, 1, 1, 0.05, rng);
  Opts o;
  o.identifier = {id_opts(2, 6, 20)};
  Ctrl ctl(plant, Mat::Identity(4, 4), Mat::Identity(1, 1), o);
  ArSignal sig(kStable3, 0.05);
  Vec x = Vec::Ones(4), z(1);
  for (int k = 0; k < 40; ++k) {
    z << sig.next(rng);
    if (k % 7 == 3) z(0) = std::numeric_limits<double>::quiet_NaN();
    if (k % 11 == 5) z(0) = -std::numeric_limits<double>::infinity();
    const Vec& u = ctl.update({0.05 * k, x, z});
    ASSERT_TRUE(u.allFinite());
    if (!std::isfinite(z(0))) {
      EXPECT_EQ(ctl.diagnostics().fallback_reason, FallbackReason::NonFiniteDisturbance);
      EXPECT_LT((u + ctl.plant_gain() * x).norm(), 1e-12);  // the plant LQR, not a held control
    }
  }
  // Recovers once the window (capacity 20 + n_max 2) holds post-gap samples
  // only: the last non-finite sample was k = 38, k = 39 was the first of the
  // 22 refill samples.
  for (int k = 0; k < 21; ++k) {
    z << sig.next(rng);
    ctl.update({2.0 + 0.05 * k, x, z});
    EXPECT_EQ(ctl.diagnostics().fallback_reason, FallbackReason::IdentificationNotReady) << k;
  }
  z << sig.next(rng);
  ctl.update({3.2, x, z});
  EXPECT_FALSE(ctl.diagnostics().fallback_active);
}

// A DARE that fails inside update() (Exact policy, update_riccati capped):
// the last valid law is kept, reported, and the controller recovers.
TEST(ArLqrInfinite, SolverFailureKeepsLastValidLawAndRecovers) {
  std::mt19937 rng(51);
  const auto plant = random_plant(2, 1, 1, 0.05, rng);
  for (ArLqrPath path : {ArLqrPath::Structured, ArLqrPath::Naive}) {
    Opts o;
    o.identifier = {id_opts(1, 4, 8)};
    o.alpha_policy = AlphaPolicy::Exact;
    o.path = path;
    o.update_riccati.max_iterations = 1;
    o.update_riccati.max_refinement_steps = 0;
    o.update_riccati.check_assumptions = false;
    Ctrl ctl(plant, Mat::Identity(4, 4), Mat::Identity(1, 1), o);
    Vec x = Vec::Ones(4), z(1);
    Mat Kx_ok, Kz_ok;
    int failures = 0;
    for (int k = 0; k < 30; ++k) {
      // stable AR(1) (0.5), then unstable (1.2: alpha < 1 needs a DARE), then stable again (0.6)
      const double v = k < 10 ? std::pow(0.5, k) : (k < 20 ? std::pow(1.2, k - 9) : std::pow(0.6, k - 19));
      z << v;
      const Vec u = ctl.update({0.05 * k, x, z});
      ASSERT_TRUE(u.allFinite());
      const auto& d = ctl.diagnostics();
      if (!d.fallback_active && k >= 4) {
        Kx_ok = d.state_gain;
        Kz_ok = d.disturbance_gain;
      }
      if (k >= 4 && k < 10) {
        // Structured: alpha = 1 is cached, no DARE in update. Naive: the
        // augmented DARE fails with one doubling step.
        EXPECT_EQ(d.fallback_active, path == ArLqrPath::Naive) << k << " " << d.phase;
      }
      if (k >= 12 && k < 20) {
        EXPECT_TRUE(d.fallback_active);
        EXPECT_EQ(d.fallback_reason, FallbackReason::SolverFailed);
        ++failures;
        if (path == ArLqrPath::Structured) {
          // the last valid law applied to the current sample
          EXPECT_EQ(d.state_gain, Kx_ok);
          EXPECT_EQ(d.disturbance_gain, Kz_ok);
          EXPECT_NEAR(u(0), -(Kx_ok * x)(0) - Kz_ok(0, 0) * v, 1e-12);
        } else {
          EXPECT_NEAR(u(0), -(ctl.plant_gain() * x)(0), 1e-12);  // no valid law yet: plant LQR
        }
      }
      if (path == ArLqrPath::Structured && k >= 28) { EXPECT_FALSE(d.fallback_active) << k << " " << d.phase; }
    }
    EXPECT_EQ(failures, 8);
  }
}

TEST(ArLqrInfinite, ConstructorPreconditionsThrowNamingTheArgument) {
  std::mt19937 rng(61);
  const auto plant = random_plant(2, 1, 1, 0.05, rng);
  const Mat Q = Mat::Identity(4, 4), R = Mat::Identity(1, 1);
  auto expect_arg = [](auto&& f, const std::string& arg) {
    try {
      f();
      ADD_FAILURE() << "expected an exception naming " << arg;
    } catch (const adastab::InvalidArgument& e) {
      EXPECT_EQ(e.argument(), arg) << e.what();
    }
  };
  {
    auto p = plant;
    p.Ad = Mat::Identity(4, 3);
    expect_arg([&] { Ctrl c(p, Q, R); }, "plant.Ad");
  }
  {
    auto p = plant;
    p.Bd = Mat::Ones(3, 1);
    expect_arg([&] { Ctrl c(p, Q, R); }, "plant.Bd");
  }
  {
    auto p = plant;
    p.Bzd = Mat::Zero(4, 0);
    expect_arg([&] { Ctrl c(p, Q, R); }, "plant.Bzd");
  }
  {
    auto p = plant;
    p.Ad(0, 0) = std::numeric_limits<double>::quiet_NaN();
    expect_arg([&] { Ctrl c(p, Q, R); }, "plant.Ad");
  }
  expect_arg([&] { Ctrl c(plant, Mat::Identity(3, 3), R); }, "Q");
  expect_arg([&] { Ctrl c(plant, -Q, R); }, "Q");
  expect_arg([&] { Ctrl c(plant, Q, Mat::Zero(1, 1)); }, "R");
  expect_arg([&] { Ctrl c(plant, Q, Mat::Identity(2, 2)); }, "R");
  for (double beta : {0.0, 1.0, -0.5, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
    Opts o;
    o.beta = beta;
    expect_arg([&] { Ctrl c(plant, Q, R, o); }, "options.beta");
  }
  {
    Opts o;
    o.alpha_grid_growth = 1.0;
    expect_arg([&] { Ctrl c(plant, Q, R, o); }, "options.alpha_grid_growth");
    o = Opts();
    o.alpha_min = 0.0;
    expect_arg([&] { Ctrl c(plant, Q, R, o); }, "options.alpha_min");
    o = Opts();
    o.identifier = {id_opts(4, 4, 40)};  // S_min < n_max + 1
    expect_arg([&] { Ctrl c(plant, Q, R, o); }, "options.identifier.min_samples");
    o.identifier = {id_opts(4, 20, 10)};  // S < S_min
    expect_arg([&] { Ctrl c(plant, Q, R, o); }, "options.identifier.capacity");
    o.identifier = {id_opts(2, 8, 20), id_opts(2, 8, 20)};  // two entries for one channel
    expect_arg([&] { Ctrl c(plant, Q, R, o); }, "options.identifier");
  }
  {
    auto sys = adastab::test::mechanical_system<double>(2, 1, rng);
    const Mat Bz = Mat::Ones(4, 1);
    expect_arg([&] { Ctrl c(sys.A, sys.B, Bz, 0.0, Q, R); }, "h");
    expect_arg([&] { Ctrl c(sys.A, sys.B, Bz, -0.1, Q, R); }, "h");
    EXPECT_NO_THROW(Ctrl c(sys.A, sys.B, Bz, 0.05, Q, R));
  }
  {
    // (Ad, Bd) not stabilisable: an unstable uncontrollable mode.
    DiscretePlant<double> p;
    p.Ad = Mat::Identity(2, 2) * 1.1;
    p.Bd = Mat::Zero(2, 1);
    p.Bd(0, 0) = 1;
    p.Bzd = Mat::Ones(2, 1);
    EXPECT_THROW(Ctrl c(p, Mat::Identity(2, 2), R), adastab::NotWellPosedError);
  }
}

TEST(ArLqrInfinite, ResetRestoresTheInitialState) {
  std::mt19937 rng(71);
  const auto plant = random_plant(2, 1, 1, 0.05, rng);
  Opts o;
  o.identifier = {id_opts(2, 6, 20)};
  Ctrl ctl(plant, Mat::Identity(4, 4), Mat::Identity(1, 1), o);
  ArSignal sig(kStable3, 0.05);
  Vec x = Vec::Ones(4), z(1);
  std::vector<double> first;
  for (int pass = 0; pass < 2; ++pass) {
    std::mt19937 r2(5);
    ArSignal s2(kStable3, 0.05);
    for (int k = 0; k < 15; ++k) {
      z << s2.next(r2);
      const Vec u = ctl.update({0.05 * k, x, z});
      if (pass == 0) first.push_back(u(0));
      else { EXPECT_EQ(u(0), first[static_cast<std::size_t>(k)]); }
    }
    ctl.reset();
    EXPECT_EQ(ctl.diagnostics().updates, 0);
  }
}

// The usage example of docs/controllers_ar_lqr.md (kept identical).
TEST(ArLqrInfinite, DocumentationExampleCompilesAndRuns) {
  // --- begin example ---
  using namespace adastab;
  Eigen::MatrixXd A(2, 2), B(2, 1), Bz(2, 1);
  A << 0, 1, -4, -0.2;  // a lightly damped oscillator
  B << 0, 1;
  Bz << 0, 1;
  control::ArLqrInfiniteOptions<double> opt;
  opt.identifier.resize(1);
  opt.identifier[0].n_max = 4;         // AR orders 1..4 (FPE picks one)
  opt.identifier[0].min_samples = 20;  // S_min
  opt.identifier[0].capacity = 100;    // S
  opt.beta = 0.99;                     // alpha = beta / rho when rho >= beta
  control::ArLqrInfinite<double> ctl(A, B, Bz, /*h=*/0.05, Eigen::MatrixXd::Identity(2, 2),
                                     Eigen::MatrixXd::Identity(1, 1), opt);
  ctl.set_saturation(Eigen::VectorXd::Constant(1, -10.0), Eigen::VectorXd::Constant(1, 10.0));
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2), z(1);
  for (int i = 0; i < 200; ++i) {
    z << std::sin(0.1 * i);                               // measured disturbance z(t_i)
    const Eigen::VectorXd& u = ctl.update({0.05 * i, x, z});  // control held over [t_i, t_i+1)
    x = ctl.plant().Ad * x + ctl.plant().Bd * u + ctl.plant().Bzd * z;
  }
  const auto& d = ctl.diagnostics();  // d.ar_order, d.alpha, d.disturbance_gain, d.fallback_active ...
  // --- end example ---
  EXPECT_FALSE(d.fallback_active);
  EXPECT_GE(d.ar_order, 2);
  EXPECT_LT(d.alpha, 1.0);
}

}  // namespace

// ---------------------------------------------------------------------------
// Issue 13, item 2: DARE(alpha Ad, alpha Bd) only makes alpha (Ad - Bd K_x)
// stable, not Ad - Bd K_x. On this plant (eigenvalues 0.9 and 0.8) alpha =
// 0.85 gives rho(Ad - Bd K_x) = 1.099 and alpha = 0.8 gives 1.165.
DiscretePlant<double> shift_destabilised_plant() {
  DiscretePlant<double> p;
  p.Ad.resize(2, 2);
  p.Ad << 1.8, -1.5, 0.6, -0.1;
  p.Bd.resize(2, 1);
  p.Bd << -2.4, -2.2;
  p.Bzd.resize(2, 1);
  p.Bzd << 1.0, 0.0;
  return p;
}

// The oracle: eigenvalues of the closed loop, computed here.
double closed_loop_rho(const DiscretePlant<double>& p, const Mat& K) {
  return (p.Ad - p.Bd * K).eigenvalues().cwiseAbs().maxCoeff();
}

TEST(ArLqrInfinite, ShiftedGainCounterexampleIsReal) {
  // The premise, from an independent DARE solve at alpha = 0.85.
  const auto p = shift_destabilised_plant();
  adastab::linalg::RiccatiOptions<double> ro;
  ro.alpha = 0.85;
  const auto res = adastab::linalg::solve_dare(p.Ad, p.Bd, Mat::Identity(2, 2), Mat::Identity(1, 1), ro);
  EXPECT_NEAR(closed_loop_rho(p, res.K), 1.099, 1e-3);
}

// z = 1.15^k: AR(1) with rho = 1.15, alpha = 0.99 / 1.15 = 0.861, on the grid
// rounded down into the destabilising range. Every applied state gain must
// keep eig(Ad - Bd K) inside the unit circle, on every policy and path.
TEST(ArLqrInfinite, NeverAppliesADestabilisingShiftedGain) {
  const auto p = shift_destabilised_plant();
  for (AlphaPolicy policy : {AlphaPolicy::Cached, AlphaPolicy::Exact})
    for (ArLqrPath path : {ArLqrPath::Structured, ArLqrPath::Naive}) {
      SCOPED_TRACE(std::string(policy == AlphaPolicy::Cached ? "cached " : "exact ") +
                   (path == ArLqrPath::Naive ? "naive" : "structured"));
      Opts o;
      o.identifier = {id_opts(1, 3, 12)};
      o.alpha_policy = policy;
      o.path = path;
      Ctrl ctl(p, Mat::Identity(2, 2), Mat::Identity(1, 1), o);
      Vec x = Vec::Zero(2), z(1);
      int shifted = 0, raised = 0;
      for (int k = 0; k < 40; ++k) {
        z << std::pow(1.15, k);
        const Vec u = ctl.update({0.01 * k, x, z});
        ASSERT_TRUE(u.allFinite());
        const auto& d = ctl.diagnostics();
        const double rho_cl = closed_loop_rho(p, d.state_gain);
        ASSERT_LT(rho_cl, 1.0) << "k = " << k << " alpha = " << d.alpha;
        EXPECT_NEAR(d.closed_loop_radius, rho_cl, 1e-9) << "k = " << k;
        if (d.alpha < 1.0) ++shifted;
        if (d.fallback_reason == FallbackReason::DestabilisingGain) {
          ++raised;
          EXPECT_GT(d.alpha, 0.99 / 1.15);  // the raise goes up, never down
        }
        x = p.Ad * x + p.Bd * u + p.Bzd * z;
      }
      if (path == ArLqrPath::Structured) {
        EXPECT_GT(shifted, 0);  // the shift did take place
        EXPECT_GT(raised, 0);   // and the diagnostics said that alpha was raised
      }
      // Naive: at the raised alpha, alpha rho(A_z) > 1 and the augmented DARE
      // has no stabilising solution; the update keeps the last valid law.
    }
}

// Every grid entry: drive the cached controller onto alpha_k (z = rho^k with
// beta / rho just above alpha_k) and check the applied gain.
TEST(ArLqrInfinite, NoGridEntryAppliesADestabilisingGain) {
  const auto p = shift_destabilised_plant();
  Opts o;
  o.identifier = {id_opts(1, 3, 12)};
  Ctrl ctl(p, Mat::Identity(2, 2), Mat::Identity(1, 1), o);
  const auto grid = ctl.alpha_grid();
  const auto radii = ctl.grid_closed_loop_radii();
  ASSERT_GT(grid.size(), 10u);
  ASSERT_EQ(radii.size(), grid.size());
  int unstable_entries = 0;
  adastab::linalg::RiccatiOptions<double> ro;
  for (std::size_t k = 1; k < grid.size(); ++k) {
    ro.alpha = grid[k];
    const auto res = adastab::linalg::solve_dare(p.Ad, p.Bd, Mat::Identity(2, 2), Mat::Identity(1, 1), ro);
    if (closed_loop_rho(p, res.K) >= 1.0) ++unstable_entries;
    EXPECT_NEAR(radii[k], closed_loop_rho(p, res.K), 1e-9) << "grid alpha " << grid[k];
    const double rho = o.beta / grid[k] * (1 - 1e-9);
    ctl.reset();
    Vec x = Vec::Zero(2), z(1);
    for (int i = 0; i < 8; ++i) {
      z << std::pow(rho, i);
      ctl.update({0.01 * i, x, z});
      ASSERT_LT(closed_loop_rho(p, ctl.diagnostics().state_gain), 1.0) << "grid alpha " << grid[k];
    }
    EXPECT_GE(ctl.diagnostics().alpha, grid[k]) << "grid alpha " << grid[k];
  }
  EXPECT_GT(unstable_entries, 0);  // the grid does contain destabilising entries
}

// Exact must honour alpha_min: rho = 1.3 asks for alpha = 0.76 < 0.8.
TEST(ArLqrInfinite, ExactPolicyHonoursAlphaMin) {
  std::mt19937 rng(81);
  const auto plant = random_plant(2, 1, 1, 0.05, rng);
  Opts o;
  o.identifier = {id_opts(1, 3, 12)};
  o.alpha_policy = AlphaPolicy::Exact;
  Ctrl ctl(plant, Mat::Identity(4, 4), Mat::Identity(1, 1), o);
  Vec x = Vec::Ones(4), z(1);
  for (int k = 0; k < 20; ++k) {
    z << std::pow(1.3, k);
    ctl.update({0.05 * k, x, z});
    EXPECT_GE(ctl.diagnostics().alpha, o.alpha_min) << k;
  }
}

// A model too unstable for the shift (rho = 1.3: alpha = beta / rho = 0.76 <
// alpha_min = 0.8) is reported as such, not as a failed solve: the diagnostics
// record of a run must tell a user which of the two happened. Both policies.
TEST(ArLqrInfinite, AlphaBelowTheMinimumIsReportedAsSuch) {
  for (const AlphaPolicy policy : {AlphaPolicy::Cached, AlphaPolicy::Exact}) {
    std::mt19937 rng(82);
    const auto plant = random_plant(2, 1, 1, 0.05, rng);
    Opts o;
    o.identifier = {id_opts(1, 3, 12)};
    o.alpha_policy = policy;
    Ctrl ctl(plant, Mat::Identity(4, 4), Mat::Identity(1, 1), o);
    Vec x = Vec::Ones(4), z(1);
    int below = 0;
    for (int k = 0; k < 20; ++k) {
      z << std::pow(1.3, k);
      ctl.update({0.05 * k, x, z});
      const auto& d = ctl.diagnostics();
      if (d.ar_order == 0) continue;  // identification not ready
      EXPECT_NEAR(d.disturbance_model_radius, 1.3, 1e-9) << k;
      EXPECT_TRUE(d.fallback_active) << k;
      EXPECT_EQ(d.fallback_reason, FallbackReason::AlphaBelowMinimum) << k;
      ++below;
    }
    EXPECT_GT(below, 10);
    EXPECT_STREQ(adastab::to_key(FallbackReason::AlphaBelowMinimum), "alpha_below_minimum");
  }
}

// Issue 13, item 3: a dead disturbance sensor. Ad = 1.05, finite x, NaN z for
// 200 steps: the plant LQR must keep |x| bounded (holding the last control
// lets it grow as 1.05^k), and the identifier must restart after the gap.
TEST(ArLqrInfinite, DeadDisturbanceSensorKeepsStateFeedback) {
  DiscretePlant<double> p;
  p.Ad = Mat::Constant(1, 1, 1.05);
  p.Bd = Mat::Constant(1, 1, 1.0);
  p.Bzd = Mat::Constant(1, 1, 1.0);
  Opts o;
  o.identifier = {id_opts(1, 3, 10)};
  Ctrl ctl(p, Mat::Identity(1, 1), Mat::Identity(1, 1), o);
  Vec x(1), z(1);
  x << 1.0;
  int not_ready_at_start = 0;
  for (int k = 0; k < 20; ++k) {
    z << 0.01 * std::pow(0.9, k);
    const Vec u = ctl.update({0.01 * k, x, z});
    if (ctl.diagnostics().fallback_reason == FallbackReason::IdentificationNotReady) ++not_ready_at_start;
    x = p.Ad * x + p.Bd * u + p.Bzd * z;
  }
  ASSERT_EQ(not_ready_at_start, 2);  // S_min - 1
  x << 1.0;
  double worst = 0;
  for (int k = 20; k < 220; ++k) {
    z << std::numeric_limits<double>::quiet_NaN();
    const Vec u = ctl.update({0.01 * k, x, z});
    ASSERT_TRUE(u.allFinite());
    x = p.Ad * x + p.Bd * u;  // the true disturbance is zero; only its sensor is dead
    worst = std::max(worst, std::abs(x(0)));
  }
  // Physical bound: the scalar closed loop 1.05 - K is a contraction.
  EXPECT_LE(worst, 1.0);
  EXPECT_LT(std::abs(x(0)), 1e-6);
  // After the gap the samples before and after it are not adjacent: every
  // model the controller uses is the exact AR(1) of the new segment, theta =
  // 0.9 (a fit across the gap, 0.01 after 0.01 * 0.9^19, would not be).
  int models_after = 0;
  for (int k = 220; k < 260; ++k) {
    z << 0.01 * std::pow(0.9, k - 220);
    const Vec u = ctl.update({0.01 * k, x, z});
    const auto& d = ctl.diagnostics();
    if (!d.fallback_active && d.ar_order == 1) {
      ++models_after;
      EXPECT_NEAR(d.ar_coefficients(0), 0.9, 1e-9) << "k = " << k;
    }
    x = p.Ad * x + p.Bd * u + p.Bzd * z;
  }
  EXPECT_GT(models_after, 0);
}

// Issue 13, item 7: the grid size is capped (growth 1.001 meant 3999 DAREs
// at construction).
TEST(ArLqrInfinite, AlphaGridSizeIsCapped) {
  std::mt19937 rng(82);
  const auto plant = random_plant(1, 1, 1, 0.05, rng);
  Opts o;
  o.alpha_grid_growth = 1.001;
  try {
    Ctrl c(plant, Mat::Identity(2, 2), Mat::Identity(1, 1), o);
    ADD_FAILURE() << "no exception; grid size " << c.alpha_grid().size();
  } catch (const adastab::InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "options.alpha_grid_growth") << e.what();
    EXPECT_NE(std::string(e.what()).find("1000"), std::string::npos) << e.what();
  }
}

// Issue 13, item 7: a cross term N (n x m) in the controller's Riccati
// options would reach the augmented DARE with the wrong size (and the
// structured formulas have no cross term, Eq. (3.46)): rejected up front.
TEST(ArLqrInfinite, CrossTermInRiccatiOptionsIsRejected) {
  std::mt19937 rng(83);
  const auto plant = random_plant(2, 1, 1, 0.05, rng);
  for (int which = 0; which < 2; ++which) {
    Opts o;
    o.path = ArLqrPath::Naive;
    (which == 0 ? o.update_riccati : o.riccati).N = Mat::Zero(4, 1);
    const std::string arg = which == 0 ? "options.update_riccati.N" : "options.riccati.N";
    try {
      Ctrl c(plant, Mat::Identity(4, 4), Mat::Identity(1, 1), o);
      ADD_FAILURE() << "no exception for " << arg;
    } catch (const adastab::InvalidArgument& e) {
      EXPECT_EQ(e.argument(), arg) << e.what();
    }
  }
}

// Issue 13, item 7: the Gelfand option (k = 8, inf-norm) overestimates rho of
// a stable companion matrix by tens of per cent (here 0.95 -> 1.15, above
// beta: a stable model would be shifted; the review measured 1.27-1.79 for
// rho 0.9-0.98, below alpha_min: a cache miss every update). The controller
// computes the exact rho from the Schur forms it needs anyway, so the option
// is removed.
template <typename T, typename = void>
struct HasGelfandOption : std::false_type {};
template <typename T>
struct HasGelfandOption<T, std::void_t<decltype(std::declval<T&>().use_gelfand_bound)>> : std::true_type {};

TEST(ArLqrInfinite, GelfandOptionIsRemoved) {
  Mat Az(2, 2);
  Az << 2 * 0.95 * std::cos(0.3), -0.95 * 0.95, 1, 0;
  EXPECT_NEAR(Az.eigenvalues().cwiseAbs().maxCoeff(), 0.95, 1e-12);
  EXPECT_GT(adastab::linalg::gelfand_bound(Az, 8), 1.15 * 0.95);  // not within a few per cent
  EXPECT_FALSE(HasGelfandOption<Opts>::value);
}
