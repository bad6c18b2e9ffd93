// ClippedLqr (Dyke et al. 1996 clipped-optimal control, LQR primary
// controller) on the beam of Sec. 5.3: the design model derived from B_j
// against the beam's physics, the realised force equals the LQR force
// whenever the damper can produce it, the SVD factorisation's invariance, the
// on/off law, passivity (energy never increases along an exact sampled
// closed-loop simulation), preconditions and the allocation-free update.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
#include "support/allocation_counter.hpp"  // counts every allocation of the process

#include "adastab/baseline/clipped_lqr.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "baseline/beam_test_support.hpp"

namespace {
using adastab::baseline::ClippedLqr;
using adastab::baseline::ClippedLqrOptions;
using adastab::baseline::ClippedMode;
using adastab::test::SemiActiveBeam;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using Ctrl = ClippedLqr<double>;
using Opts = ClippedLqrOptions<double>;

// Supports away from the nodes of modes 1..5 (the thesis' 0.2/0.4/0.6/0.8 L
// leave mode 5 undamped and uncontrollable, see the last test).
const std::vector<double> kPositions{0.13, 0.37, 0.58, 0.81};
const double kR = 1e-10;  // force weight [1/N^2] against Q = (2/L) I on the modal deflections

Mat force_directions(const SemiActiveBeam& b) {
  Mat Bf(2 * b.n, static_cast<Eigen::Index>(b.g.size()));
  for (int j = 0; j < Bf.cols(); ++j) Bf.col(j) = b.force_direction(j);
  return Bf;
}

// The undamped beam + springs, written from the physics (not from A, B_j).
Mat undamped(const SemiActiveBeam& b) {
  Mat A = Mat::Zero(2 * b.n, 2 * b.n);
  A.topRightCorner(b.n, b.n).setIdentity();
  A.bottomLeftCorner(b.n, b.n) = -b.K / b.mu;
  return A;
}

Opts physical_options(const SemiActiveBeam& b) {
  Opts o;
  o.force_directions = force_directions(b);
  o.zero_force_control = Vec::Constant(static_cast<Eigen::Index>(b.g.size()), b.zero_force_u());
  return o;
}

Vec random_state(std::mt19937& rng, int n) {
  std::normal_distribution<double> d(0.0, 1.0);
  Vec x(2 * n);
  for (int i = 0; i < 2 * n; ++i) x(i) = (i < n ? 0.05 : 0.02) * d(rng);
  return x;
}

TEST(ClippedLqr, DesignModelIsTheUndampedBeamAndGainIsItsLqr) {
  const SemiActiveBeam b = adastab::test::semi_active_beam(5, kPositions);
  const Mat R = kR * Mat::Identity(4, 4);
  const Ctrl c(b.A, b.B, b.Bz, b.umin, b.umax, b.Q, R, physical_options(b));
  const Mat Ad = undamped(b);
  EXPECT_LT((c.design_matrix() - Ad).norm(), 1e-12 * Ad.norm());
  const auto care = adastab::linalg::solve_care(Ad, force_directions(b), b.Q, R);
  EXPECT_LT((c.gain() - care.K).norm(), 1e-12 * care.K.norm());
  // y_j'x = c_half w_t(a_j): the factorisation of Eq. (5.75).
  for (int j = 0; j < 4; ++j) {
    const Eigen::RowVectorXd y = b.c_half() * b.support_velocity_row(j);
    EXPECT_LT((c.velocity_rows().row(j) - y).norm(), 1e-12 * y.norm());
  }
}

TEST(ClippedLqr, RealisesTheLqrForceWheneverTheDamperCan) {
  const SemiActiveBeam b = adastab::test::semi_active_beam(5, kPositions);
  const Mat R = kR * Mat::Identity(4, 4);
  Ctrl c(b.A, b.B, b.Bz, b.umin, b.umax, b.Q, R, physical_options(b));
  const Mat K = adastab::linalg::solve_care(undamped(b), force_directions(b), b.Q, R).K;
  const double u0 = b.zero_force_u();
  std::mt19937 rng(5);
  int followed = 0, saturated = 0, wrong_sign = 0;
  for (int s = 0; s < 400; ++s) {
    const Vec x = random_state(rng, b.n);
    const Vec u = c.update(Ctrl::Input(0.01 * s, x));
    const Vec f = -K * x;
    for (int j = 0; j < 4; ++j) {
      const double y = b.c_half() * (b.support_velocity_row(j) * x)(0);  // c_half w_t(a_j)
      const double ureq = u0 + f(j) / y;
      if (ureq >= -1 && ureq <= 1) {
        ++followed;
        EXPECT_NEAR((u(j) - u0) * y, f(j), 1e-9 * std::abs(f(j)));  // the damper force c_j(u) w_t = f_d
      } else if (ureq > 1) {
        ++saturated;
        EXPECT_EQ(u(j), 1.0);
      } else {
        EXPECT_EQ(u(j), -1.0);
        if (f(j) * y < 0) ++wrong_sign;
      }
    }
  }
  std::printf("followed %d, saturated %d, wrong sign (minimal control) %d of %d\n", followed, saturated,
              wrong_sign, 400 * 4);
  EXPECT_GT(followed, 50);
  EXPECT_GT(saturated, 50);
  EXPECT_GT(wrong_sign, 50);
}

TEST(ClippedLqr, SvdFactorisationGivesTheSameLawWithRescaledR) {
  const SemiActiveBeam b = adastab::test::semi_active_beam(5, kPositions);
  const Mat R = kR * Vec::LinSpaced(4, 1, 2).asDiagonal();
  Opts o = physical_options(b);
  Ctrl phys(b.A, b.B, b.Bz, b.umin, b.umax, b.Q, R, o);
  o.force_directions.resize(0, 0);
  const Ctrl probe(b.A, b.B, b.Bz, b.umin, b.umax, b.Q, R, o);
  // b_svd = s b_phys; the law is invariant with R_svd = S R S.
  Vec s(4);
  for (int j = 0; j < 4; ++j) {
    const Vec bp = b.force_direction(j), bs = probe.force_directions().col(j);
    s(j) = bs.dot(bp) / bp.squaredNorm();
    EXPECT_LT((bs - s(j) * bp).norm(), 1e-10 * bs.norm());
  }
  const Mat Rs = s.asDiagonal() * R * s.asDiagonal();
  Ctrl svd(b.A, b.B, b.Bz, b.umin, b.umax, b.Q, Rs, o);
  std::mt19937 rng(8);
  for (int k = 0; k < 100; ++k) {
    const Vec x = random_state(rng, b.n);
    const Vec u1 = phys.update(Ctrl::Input(0, x)), u2 = svd.update(Ctrl::Input(0, x));
    EXPECT_LT((u1 - u2).lpNorm<Eigen::Infinity>(), 1e-7);
  }
}

TEST(ClippedLqr, OnOffFollowsDykesLaw) {
  const SemiActiveBeam b = adastab::test::semi_active_beam(5, kPositions);
  const Mat R = kR * Mat::Identity(4, 4);
  Opts o = physical_options(b);
  o.mode = ClippedMode::OnOff;
  Ctrl c(b.A, b.B, b.Bz, b.umin, b.umax, b.Q, R, o);
  EXPECT_EQ(c.mode(), ClippedMode::OnOff);
  const Mat K = adastab::linalg::solve_care(undamped(b), force_directions(b), b.Q, R).K;
  const double u0 = b.zero_force_u();
  std::mt19937 rng(9);
  Vec prev = b.umin;
  int on = 0, off = 0;
  for (int s = 0; s < 300; ++s) {
    const Vec x = random_state(rng, b.n);
    const Vec u = c.update(Ctrl::Input(0, x));
    const Vec f = -K * x;
    for (int j = 0; j < 4; ++j) {
      const double y = b.c_half() * (b.support_velocity_row(j) * x)(0);
      const double fnow = (prev(j) - u0) * y;  // force with the held control
      const bool want_on = (f(j) - fnow) * fnow > 0;  // Dyke et al.: H((f_c - f) f)
      EXPECT_EQ(u(j), want_on ? 1.0 : -1.0) << "sample " << s << " damper " << j;
      (want_on ? on : off)++;
    }
    prev = u;
  }
  EXPECT_GT(on, 100);
  EXPECT_GT(off, 100);
  c.reset();
  EXPECT_EQ(c.diagnostics().updates, 0);
}

// Exact ZOH closed loop: x_{k+1} = expm((A + sum u_j B_j) h) x_k.
TEST(ClippedLqr, NeverInjectsEnergy) {
  const SemiActiveBeam b = adastab::test::semi_active_beam(5, kPositions);
  const Mat R = kR * Mat::Identity(4, 4);
  for (ClippedMode mode : {ClippedMode::Continuous, ClippedMode::OnOff}) {
    Opts o = physical_options(b);
    o.mode = mode;
    Ctrl c(b.A, b.B, b.Bz, b.umin, b.umax, b.Q, R, o);
    // The structure without dampers is conservative: W A_d + A_d' W = 0.
    EXPECT_LT((b.W * c.design_matrix() + c.design_matrix().transpose() * b.W).norm(), 1e-9 * b.W.norm());
    Vec x = Vec::Zero(2 * b.n);
    x.head(b.n) << -0.1, 0.02, 0.01, -0.005, 0.002;
    x.tail(b.n) << 0.01, -0.02, 0.0, 0.01, 0.0;
    const double h = 0.05;
    double E = 0.5 * x.dot(b.W * x), J = 0;
    const double E0 = E;
    int wrong_sign = 0;
    for (int k = 0; k < 1200; ++k) {
      const Vec u = c.update(Ctrl::Input(k * h, x));
      Mat Acl = b.A;
      double power = 0;
      for (int j = 0; j < 4; ++j) {
        Acl += u(j) * b.B[static_cast<std::size_t>(j)];
        // Power of the whole damper j (coefficient c_j(u) = c_half (u - u0_phys)).
        power += (u(j) - b.zero_force_u()) * x.dot(b.W * (b.B[static_cast<std::size_t>(j)] * x));
        if (c.demanded_force()(j) * c.damper_velocity()(j) < 0) ++wrong_sign;
      }
      EXPECT_LE(power, 1e-12 * E0);
      x = (Acl * h).exp() * x;
      J += h * x.dot(b.Q * x);
      const double E1 = 0.5 * x.dot(b.W * x);
      EXPECT_LE(E1, E * (1 + 1e-10)) << "step " << k;
      E = E1;
    }
    std::printf("%s: E(60 s)/E(0) = %.3e, J ~ %.4e, demanded force of the wrong sign in %d damper-samples\n",
                mode == ClippedMode::Continuous ? "continuous" : "on/off", E / E0, J, wrong_sign);
    EXPECT_GT(wrong_sign, 0);  // the clipping was exercised
    EXPECT_LT(E, 0.5 * E0);
  }
}

TEST(ClippedLqr, ThesisSupportPositionsLeaveMode5Uncontrollable) {
  // docs/interpretations.md#beam-support-positions: a_j = 0.2, 0.4, 0.6, 0.8 L are nodes of mode 5.
  const SemiActiveBeam b = adastab::test::semi_active_beam(5, {0.2, 0.4, 0.6, 0.8});
  try {
    Ctrl c(b.A, b.B, b.Bz, b.umin, b.umax, b.Q, kR * Mat::Identity(4, 4), physical_options(b));
    ADD_FAILURE() << "no throw";
  } catch (const adastab::NotWellPosedError& e) {
    EXPECT_EQ(e.argument(), "(A, B)") << e.what();
  }
}

TEST(ClippedLqr, Preconditions) {
  const SemiActiveBeam b = adastab::test::semi_active_beam(3, {0.3, 0.7});
  const Mat R = kR * Mat::Identity(2, 2);
  auto expect_arg = [&](const Opts& o, const std::vector<Mat>& B, const Mat& Q, const Mat& Rr, const Vec& umin,
                        const char* arg) {
    try {
      Ctrl c(b.A, B, b.Bz, umin, b.umax, Q, Rr, o);
      ADD_FAILURE() << "no throw for " << arg;
    } catch (const adastab::InvalidArgument& e) {
      EXPECT_EQ(e.argument(), arg) << e.what();
    }
  };
  const Opts o0 = physical_options(b);
  // Rank two / zero B_j.
  std::vector<Mat> B2 = b.B;
  B2[1] += b.B[0];
  B2[1](5, 3) += 1e-3;
  expect_arg(Opts(), B2, b.Q, R, b.umin, "B[1]");
  std::vector<Mat> B0 = b.B;
  B0[0].setZero();
  expect_arg(Opts(), B0, b.Q, R, b.umin, "B[0]");
  // A force direction outside the range of B_j.
  Opts o = o0;
  o.force_directions.col(0) = b.force_direction(1);
  expect_arg(o, b.B, b.Q, R, b.umin, "B[0]");
  o = o0;
  o.force_directions = Mat::Ones(6, 3);
  expect_arg(o, b.B, b.Q, R, b.umin, "options.force_directions");
  o = o0;
  o.force_directions.col(1).setZero();
  expect_arg(o, b.B, b.Q, R, b.umin, "options.force_directions");
  o = o0;
  o.force_directions(0, 0) = NAN;
  expect_arg(o, b.B, b.Q, R, b.umin, "options.force_directions");
  o = o0;
  o.zero_force_control = Vec::Constant(2, -0.5);  // above u_min = -1
  expect_arg(o, b.B, b.Q, R, b.umin, "options.zero_force_control");
  o.zero_force_control = Vec::Constant(3, -2);
  expect_arg(o, b.B, b.Q, R, b.umin, "options.zero_force_control");
  o = o0;
  o.rank_tolerance = -1;
  expect_arg(o, b.B, b.Q, R, b.umin, "options.rank_tolerance");
  o = o0;
  o.velocity_tolerance = NAN;
  expect_arg(o, b.B, b.Q, R, b.umin, "options.velocity_tolerance");
  o = o0;
  o.parameter_size = -1;
  expect_arg(o, b.B, b.Q, R, b.umin, "options.parameter_size");
  o = o0;
  o.riccati.N = Mat::Zero(6, 2);
  expect_arg(o, b.B, b.Q, R, b.umin, "options.riccati.N");
  // Weights.
  expect_arg(o0, b.B, b.Q, Mat::Zero(2, 2), b.umin, "R");
  expect_arg(o0, b.B, b.Q, Mat::Identity(3, 3), b.umin, "R");
  expect_arg(o0, b.B, -b.Q, R, b.umin, "Q");
  expect_arg(o0, b.B, Mat::Identity(5, 5), R, b.umin, "Q");
  // Plant.
  expect_arg(o0, b.B, b.Q, R, b.umax, "u_max");
  expect_arg(o0, {}, b.Q, R, Vec(), "B");
  EXPECT_THROW(Ctrl(b.A, b.B, Mat::Zero(5, 1), b.umin, b.umax, b.Q, R, o0), adastab::DimensionError);
  // Sizes of the input.
  Ctrl c(b.A, b.B, b.Bz, b.umin, b.umax, b.Q, R, o0);
  EXPECT_THROW(c.update(Ctrl::Input(0, Vec::Zero(5))), adastab::DimensionError);
  const Vec g = Vec::Zero(2);
  EXPECT_THROW(c.update(Ctrl::Input(0, Vec::Zero(6), Ctrl::Input::empty(), g)), adastab::DimensionError);
  Opts op = o0;
  op.parameter_size = 2;  // accepts LyapunovSwitching's parameters (p, v) and ignores them
  Ctrl cp(b.A, b.B, b.Bz, b.umin, b.umax, b.Q, R, op);
  EXPECT_NO_THROW(cp.update(Ctrl::Input(0, Vec::Zero(6), Ctrl::Input::empty(), g)));
}

TEST(ClippedLqr, NonFiniteStateAndZeroVelocity) {
  const SemiActiveBeam b = adastab::test::semi_active_beam(3, {0.3, 0.7});
  Ctrl c(b.A, b.B, b.Bz, b.umin, b.umax, b.Q, kR * Mat::Identity(2, 2), physical_options(b));
  Vec x = Vec::Zero(6);
  x(0) = 0.1;  // deflected, at rest: no damper velocity, no force possible
  EXPECT_EQ(c.update(Ctrl::Input(0, x)), b.umin);
  x(1) = NAN;
  const Vec u = c.update(Ctrl::Input(0, x));
  EXPECT_TRUE(u.allFinite());
  EXPECT_TRUE(c.diagnostics().fallback_active);
}

TEST(ClippedLqr, UpdateDoesNotAllocate) {
  const SemiActiveBeam b = adastab::test::semi_active_beam(5, kPositions);
  for (ClippedMode mode : {ClippedMode::Continuous, ClippedMode::OnOff}) {
    Opts o = physical_options(b);
    o.mode = mode;
    Ctrl c(b.A, b.B, b.Bz, b.umin, b.umax, b.Q, kR * Mat::Identity(4, 4), o);
    std::mt19937 rng(1);
    std::vector<Vec> xs;
    for (int k = 0; k < 20; ++k) xs.push_back(random_state(rng, b.n));
    c.update(Ctrl::Input(0, xs[0]));
    adastab::test::AllocationScope scope;
    for (const Vec& x : xs) c.update(Ctrl::Input(0, x));
    EXPECT_EQ(scope.allocations(), 0);
  }
}

}  // namespace
