// The beam under a moving load (thesis Sec. 5.3): the modal model against
// Euler-Bernoulli closed forms (static deflection, natural frequencies), the
// support terms against a direct evaluation of the support forces, the load
// input against the moving-load disturbance model, the four load motions
// against the printed Eqs. (5.91)-(5.94), and the precondition errors.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "adastab/control/lyapunov_switching.hpp"
#include "adastab/plants/beam_moving_load.hpp"

namespace {

using adastab::InvalidArgument;
using adastab::plants::BeamControlUnits;
using adastab::plants::BeamMovingLoad;
using adastab::plants::BeamParameters;
using adastab::plants::BeamScenario;
using adastab::plants::LoadMotion;
using adastab::plants::SupportLayout;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
const double kPi = 3.14159265358979323846;

// Deflection at x of a simply supported beam under a downward force P at a
// (Euler-Bernoulli, e.g. Gere & Timoshenko, case "concentrated load"):
// w = -P b x (L^2 - b^2 - x^2) / (6 EI L) for x <= a, b = L - a, mirrored for x > a.
double eb_point_load(double P, double a, double x, double L, double EI) {
  if (x > a) return eb_point_load(P, L - a, L - x, L, EI);
  const double b = L - a;
  return -P * b * x * (L * L - b * b - x * x) / (6.0 * EI * L);
}

// Static modal state: A x + F(s) = 0 (quasi-static load at s).
Vec static_state(const BeamMovingLoad<double>& beam, double s) {
  const Mat A = beam.A();
  return A.partialPivLu().solve(-beam.load_forcing(s));
}

template <typename F>
void expect_invalid(const char* field, F&& f) {
  try {
    f();
    ADD_FAILURE() << "expected InvalidArgument naming " << field;
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), field) << e.what();
  }
}

TEST(BeamMovingLoad, DefaultsAreTable512) {
  const BeamParameters<double> p;
  EXPECT_DOUBLE_EQ(p.mu, 1380.0);
  EXPECT_DOUBLE_EQ(p.EI, 616e6);
  EXPECT_DOUBLE_EQ(p.L, 120.0);
  EXPECT_DOUBLE_EQ(p.P, 5000 * 9.81);
  EXPECT_NEAR(p.support_stiffness(), 0.05 * 48 * 616e6 / (120.0 * 120 * 120), 1e-9);
  EXPECT_DOUBLE_EQ(p.c_min, 8e3);
  EXPECT_DOUBLE_EQ(p.c_max, 8e5);
  EXPECT_EQ(p.modes, 5);
  ASSERT_EQ(p.support_fractions.size(), 4u);
  EXPECT_DOUBLE_EQ(p.support_fractions[3], 0.82);
  EXPECT_NEAR(p.critical_speed(), 17.49, 0.005);  // Eq. (5.63)
  const BeamMovingLoad<double> beam;
  EXPECT_EQ(beam.state_dim(), 10);
  EXPECT_EQ(beam.supports(), 4);
}

// Quasi-static deflection under a point load against the closed form, on a
// bare beam (k = 0): the modal error falls like N^-3 (tail sum of l^-4 terms).
TEST(BeamMovingLoad, StaticDeflectionConvergesToEulerBernoulli) {
  BeamParameters<double> p;
  p.support_stiffness_ratio = 0;
  const double a = 0.37 * p.L;
  double prev = 1e300;
  for (int n : {5, 10, 20, 40, 80}) {
    p.modes = n;
    const BeamMovingLoad<double> beam(p);
    const Vec x = static_state(beam, a);
    EXPECT_LT(x.tail(n).norm(), 1e-12 * x.head(n).norm());  // no velocity at rest
    double err = 0, wmax = 0;
    for (int i = 1; i < 60; ++i) {
      const double xi = p.L * i / 60.0;
      const double ref = eb_point_load(p.P, a, xi, p.L, p.EI);
      err = std::max(err, std::abs(beam.deflection(x, xi) - ref));
      wmax = std::max(wmax, std::abs(ref));
    }
    const double rel = err / wmax;
    std::printf("static deflection, N = %2d modes: max relative error %.3e (w_max = %.4e m)\n", n, rel, wmax);
    EXPECT_LT(rel, prev);
    prev = rel;
    if (n == 5) {
      EXPECT_LT(rel, 2e-3);
    }
    if (n == 80) {
      EXPECT_LT(rel, 1e-6);
    }
  }
}

// With the support springs the static deflection is the bare-beam solution
// plus the spring reactions R_j = -k w(a_j), each acting through the same
// closed form (superposition); solved as a small linear system.
TEST(BeamMovingLoad, StaticDeflectionWithSupportSpringsBySuperposition) {
  BeamParameters<double> p;
  p.support_stiffness_ratio = 2.0;  // strong springs: a 2x effect, not a 5 % one
  p.modes = 80;
  const BeamMovingLoad<double> beam(p);
  const double s = 0.53 * p.L, k = p.support_stiffness();
  const int m = 4;
  std::vector<double> a(m);
  for (int j = 0; j < m; ++j) a[j] = beam.support_position(j);
  // w(a_i) = w_P(a_i) + sum_j R_j g(a_i, a_j), R_j = -k w(a_j), g = deflection per unit upward force.
  Mat Gm(m, m);
  Vec wP(m);
  for (int i = 0; i < m; ++i) {
    wP(i) = eb_point_load(p.P, s, a[i], p.L, p.EI);
    for (int j = 0; j < m; ++j) Gm(i, j) = -eb_point_load(1.0, a[j], a[i], p.L, p.EI);
  }
  const Vec ws = (Mat::Identity(m, m) + k * Gm).lu().solve(wP);
  const Vec x = static_state(beam, s);
  double err = 0, wmax = 0;
  for (int i = 1; i < 40; ++i) {
    const double xi = p.L * i / 40.0;
    double ref = eb_point_load(p.P, s, xi, p.L, p.EI);
    for (int j = 0; j < m; ++j) ref += -k * ws(j) * -eb_point_load(1.0, a[j], xi, p.L, p.EI);
    err = std::max(err, std::abs(beam.deflection(x, xi) - ref));
    wmax = std::max(wmax, std::abs(ref));
  }
  const double spring_effect = (ws - wP).norm() / wP.norm();
  std::printf("static deflection with springs (k = %.4g N/m, effect %.2f): relative error %.3e\n", k,
              spring_effect, err / wmax);
  EXPECT_GT(spring_effect, 0.3);
  EXPECT_LT(err / wmax, 2e-6);
}

// Undamped, unsupported beam (k = 0, every damper at c_min = 0): the
// eigenvalues of the state matrix are +-i (l pi / L)^2 sqrt(EI / mu).
TEST(BeamMovingLoad, NaturalFrequenciesOfTheBareBeam) {
  BeamParameters<double> p;
  p.support_stiffness_ratio = 0;
  p.c_min = 0;
  p.modes = 8;
  const BeamMovingLoad<double> beam(p);
  const Mat A0 = beam.state_matrix(Vec::Constant(4, -1.0));  // c_j = c_min = 0
  Eigen::EigenSolver<Mat> es(A0);
  std::vector<double> im;
  for (int i = 0; i < es.eigenvalues().size(); ++i) {
    EXPECT_NEAR(es.eigenvalues()(i).real(), 0.0, 1e-9);
    if (es.eigenvalues()(i).imag() > 0) im.push_back(es.eigenvalues()(i).imag());
  }
  std::sort(im.begin(), im.end());
  ASSERT_EQ(im.size(), 8u);
  for (int l = 1; l <= 8; ++l) {
    const double w = std::pow(l * kPi / p.L, 2) * std::sqrt(p.EI / p.mu);
    EXPECT_NEAR(im[l - 1], w, 1e-10 * w) << "mode " << l;
    EXPECT_NEAR(beam.bare_frequencies()(l - 1), w, 1e-12 * w);
  }
  std::printf("bare-beam omega_1 = %.6f rad/s (closed form %.6f)\n", im[0],
              std::pow(kPi / p.L, 2) * std::sqrt(p.EI / p.mu));
}

TEST(BeamMovingLoad, StructuralDampingRatioGivesModalDecay) {
  BeamParameters<double> p;
  p.support_stiffness_ratio = 0;
  p.c_min = 0;
  p.structural_damping_ratio = 0.02;
  const BeamMovingLoad<double> beam(p);
  Eigen::EigenSolver<Mat> es(beam.state_matrix(Vec::Constant(4, -1.0)));
  for (int i = 0; i < es.eigenvalues().size(); ++i) {
    const std::complex<double> lam = es.eigenvalues()(i);
    const double w = std::abs(lam);  // |lambda| = omega for a damped oscillator
    EXPECT_NEAR(-lam.real() / w, 0.02, 1e-10);
  }
}

// Independent right-hand side: the support forces evaluated from the
// deflection at a_j, projected on the modes (the weak form (5.69) term by
// term, no G_j); B_j against its central difference in u_j.
Vec direct_rhs(const BeamParameters<double>& p, const Vec& x, const Vec& u, double s) {
  const int n = static_cast<int>(p.modes);
  const double k = p.support_stiffness();
  Vec dx(2 * n);
  dx.head(n) = x.tail(n);
  for (int q = 1; q <= n; ++q) {
    double acc = -p.EI * std::pow(q * kPi / p.L, 4) * x(q - 1);
    for (std::size_t j = 0; j < p.support_fractions.size(); ++j) {
      const double aj = p.support_fractions[j] * p.L;
      double w = 0, wt = 0;
      for (int l = 1; l <= n; ++l) {
        w += 2.0 / p.L * x(l - 1) * std::sin(l * kPi * aj / p.L);
        wt += 2.0 / p.L * x(n + l - 1) * std::sin(l * kPi * aj / p.L);
      }
      const double c = (p.c_max - p.c_min) / 2 * u(j) + (p.c_max + p.c_min) / 2;  // Eq. (5.59)
      const double force = -(k * w + c * wt);  // on the beam, at a_j
      acc += force * std::sin(q * kPi * aj / p.L);
    }
    if (s >= 0 && s < p.L) acc += -p.P * std::sin(q * kPi * s / p.L);
    dx(n + q - 1) = acc / p.mu;
  }
  return dx;
}

TEST(BeamMovingLoad, SupportTermsAgainstDirectForceEvaluation) {
  BeamParameters<double> p;
  p.support_stiffness_ratio = 0.5;  // make the spring term visible
  const BeamMovingLoad<double> beam(p);
  std::mt19937 gen(7);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> ud(-1, 1);
  const std::vector<Mat> B = beam.B();
  const Mat A = beam.A();
  for (int trial = 0; trial < 5; ++trial) {
    Vec x(10), u(4);
    for (int i = 0; i < 10; ++i) x(i) = nd(gen) * (i < 5 ? 1e-2 : 1e-1);
    for (int j = 0; j < 4; ++j) u(j) = ud(gen);
    const double s = 0.1 * p.L + 20.0 * trial;
    const Vec ref = direct_rhs(p, x, u, s);
    Vec mine = A * x + beam.load_forcing(s);
    for (int j = 0; j < 4; ++j) mine += u(j) * B[j] * x;
    EXPECT_LT((mine - ref).norm(), 1e-12 * ref.norm());
    EXPECT_LT((beam.derivative(x, u, s) - ref).norm(), 1e-12 * ref.norm());
    for (int j = 0; j < 4; ++j) {
      const double du = 1e-3;
      Vec up = u, um = u;
      up(j) += du;
      um(j) -= du;
      const Vec fd = (direct_rhs(p, x, up, s) - direct_rhs(p, x, um, s)) / (2 * du);
      EXPECT_LT((B[j] * x - fd).norm(), 1e-8 * fd.norm()) << "support " << j;
    }
    // The model's own support forces against the direct evaluation at one support.
    const Vec f = beam.support_forces(x, u);
    double w0 = beam.deflection(x, beam.support_position(0)), wt0 = beam.deflection_velocity(x, beam.support_position(0));
    const double c0 = (p.c_max - p.c_min) / 2 * u(0) + (p.c_max + p.c_min) / 2;
    EXPECT_NEAR(f(0), -(p.support_stiffness() * w0 + c0 * wt0), 1e-12 * std::abs(f(0)));
  }
}

TEST(BeamMovingLoad, PhysicalAndNormalisedUnitsGiveTheSameDynamics) {
  const BeamMovingLoad<double> beam;
  const auto pn = beam.bilinear_plant(BeamControlUnits::normalised);
  const auto pp = beam.bilinear_plant(BeamControlUnits::physical);
  const Vec u = (Vec(4) << -1, -0.3, 0.5, 1).finished();
  const Vec c = beam.damper_coefficients(u);
  EXPECT_NEAR(c(0), 8e3, 1e-9);
  EXPECT_NEAR(c(3), 8e5, 1e-9);
  Mat An = pn.A, Ap = pp.A;
  for (int j = 0; j < 4; ++j) {
    An += u(j) * pn.B[j];
    Ap += c(j) * pp.B[j];
  }
  EXPECT_LT((An - Ap).norm(), 1e-12 * An.norm());
  EXPECT_LT((An - beam.state_matrix(u)).norm(), 1e-12 * An.norm());
  EXPECT_EQ(pp.u_min(2), 8e3);
  EXPECT_EQ(pp.u_max(2), 8e5);
  EXPECT_EQ(pn.u_min(0), -1.0);
  EXPECT_EQ(beam.passive_control()(1), 1.0);
}

// Support layouts (docs/interpretations.md#beam-support-positions): at 0.2/0.4/0.6/0.8 L mode 5 has a
// node at every support, so no control makes A + sum u B_j Hurwitz
// (Assumption 3.5 fails); the default staggered layout damps every mode.
TEST(BeamMovingLoad, SupportLayoutsAndAssumption35) {
  const Vec one = Vec::Ones(4), minus = -Vec::Ones(4);
  BeamParameters<double> p;
  p.support_fractions = adastab::plants::support_fractions<double>(SupportLayout::equidistant);
  const BeamMovingLoad<double> eq(p);
  ASSERT_EQ(eq.modes_at_support_nodes().size(), 1u);
  EXPECT_EQ(eq.modes_at_support_nodes()[0], 5);
  const double sa_eq = eq.spectral_abscissa(one);
  EXPECT_GT(sa_eq, -1e-9);
  const BeamMovingLoad<double> st;  // default: staggered
  EXPECT_TRUE(st.modes_at_support_nodes().empty());
  const double sa_max = st.spectral_abscissa(one), sa_min = st.spectral_abscissa(minus);
  EXPECT_LT(sa_max, 0.0);
  EXPECT_LT(sa_min, 0.0);
  p.support_fractions = adastab::plants::support_fractions<double>(SupportLayout::table_literal);
  const BeamMovingLoad<double> lit(p);
  const double sa_lit = lit.spectral_abscissa(one);
  EXPECT_LT(sa_lit, 0.0);
  EXPECT_LT((lit.G(0) - lit.G(3)).norm(), 1e-15);  // four identical channels
  p.modes = 20;
  p.support_fractions = adastab::plants::support_fractions<double>(SupportLayout::equidistant);
  EXPECT_EQ(BeamMovingLoad<double>(p).modes_at_support_nodes(), (std::vector<Eigen::Index>{5, 10, 15, 20}));
  p.support_fractions = adastab::plants::support_fractions<double>(SupportLayout::staggered);
  EXPECT_TRUE(BeamMovingLoad<double>(p).modes_at_support_nodes().empty());
  std::printf("spectral abscissa at u0 = 1: staggered %.4e, equidistant %.4e, table_literal %.4e; "
              "staggered at u0 = -1: %.4e [1/s]\n",
              sa_max, sa_eq, sa_lit, sa_min);
  EXPECT_EQ(adastab::plants::support_layout_from_string("equidistant"), SupportLayout::equidistant);
  expect_invalid("layout", [] { adastab::plants::support_layout_from_string("random"); });
}

// The plant feeds the Lyapunov switching law unchanged (dimensions of B_z
// against the disturbance model's output, gamma = [s, v]) in both units; with
// the equidistant layout its constructor rejects u0 (Assumption 3.5).
TEST(BeamMovingLoad, FeedsTheLyapunovSwitchingLaw) {
  using Output = BeamMovingLoad<double>::LoadOutput;
  const BeamMovingLoad<double> beam;
  const Vec x = static_state(beam, 30.0);
  for (BeamControlUnits units : {BeamControlUnits::normalised, BeamControlUnits::physical}) {
    for (Output out : {Output::full, Output::modal}) {
      const auto bp = beam.bilinear_plant(units, out);
      adastab::LyapunovSwitching<double> ls(bp.A, bp.B, bp.B_z, bp.u_min, bp.u_max, bp.Q,
                                            beam.passive_control(units), beam.disturbance_model(out));
      const Vec g = beam.disturbance_parameters(30.0, 13.0);
      const Vec u = ls.update(adastab::ControllerInput<double>(0.0, x, adastab::ControllerInput<double>::empty(), g));
      ASSERT_EQ(u.size(), 4);
      for (int j = 0; j < 4; ++j) {
        EXPECT_TRUE(u(j) == bp.u_min(j) || u(j) == bp.u_max(j)) << u(j);  // bang-bang
      }
    }
  }
  BeamParameters<double> p;
  p.support_fractions = adastab::plants::support_fractions<double>(SupportLayout::equidistant);
  const BeamMovingLoad<double> eq(p);
  const auto bp = eq.bilinear_plant();
  try {
    adastab::LyapunovSwitching<double> ls(bp.A, bp.B, bp.B_z, bp.u_min, bp.u_max, bp.Q, eq.passive_control(),
                                          eq.disturbance_model());
    ADD_FAILURE() << "expected NotWellPosedError: mode 5 undamped";
  } catch (const adastab::NotWellPosedError& e) {
    EXPECT_EQ(e.argument(), "u0") << e.what();
  }
}

// x'Qx = int_0^L w^2 dxi (Eq. (5.79)), checked by composite Simpson quadrature.
TEST(BeamMovingLoad, CostWeightIsTheSpatialIntegralOfTheSquaredDeflection) {
  const BeamMovingLoad<double> beam;
  std::mt19937 gen(3);
  std::normal_distribution<double> nd;
  Vec x(10);
  for (int i = 0; i < 10; ++i) x(i) = nd(gen);
  const int N = 2000;
  const double L = beam.parameters().L, hq = L / N;
  double I = 0;
  for (int i = 0; i <= N; ++i) {
    const double w = beam.deflection(x, i * hq);
    I += (i == 0 || i == N ? 1 : (i % 2 ? 4 : 2)) * w * w;
  }
  I *= hq / 3;
  EXPECT_NEAR(x.dot(beam.Q() * x), I, 1e-10 * I);
  EXPECT_NEAR(beam.running_cost(x), I, 1e-10 * I);
}

// The load input and the moving-load disturbance model agree: at gamma =
// [s, v], B_z C_z x_z0 = F(s), and propagating x_z over tau gives F(s + v tau).
TEST(BeamMovingLoad, LoadInputMatchesTheMovingLoadModel) {
  const BeamMovingLoad<double> beam;
  const double L = beam.parameters().L;
  EXPECT_EQ(beam.load_input(-1.0).norm(), 0.0);
  EXPECT_EQ(beam.load_input(L).norm(), 0.0);
  EXPECT_EQ(beam.load_input(L + 5).norm(), 0.0);
  EXPECT_LT(beam.load_input(1e-9 * L).norm(), 1e-9);  // continuous at the ends
  using Output = BeamMovingLoad<double>::LoadOutput;
  for (Output out : {Output::full, Output::modal}) {
    const auto model = beam.disturbance_model(out);
    const Mat Bz = beam.disturbance_input(out);
    const double s = 33.0, v = 13.0;
    const auto r = model->realisation(beam.disturbance_parameters(s, v));
    EXPECT_LT((Bz * r.C_z * r.x_z0 - beam.load_forcing(s)).norm(), 1e-12 * beam.load_forcing(s).norm());
    for (double tau : {0.1, 0.5, 2.0}) {
      const Mat E = (r.A_z * tau).exp();
      const Vec F = beam.load_forcing(s + v * tau);
      EXPECT_LT((Bz * r.C_z * E * r.x_z0 - F).norm(), 1e-9 * F.norm()) << "tau = " << tau;
    }
  }
  // P b(s) = F(s), and b has no displacement rows.
  const Vec b = beam.load_input(50.0);
  EXPECT_EQ(b.head(5).norm(), 0.0);
  EXPECT_LT((beam.parameters().P * b - beam.load_forcing(50.0)).norm(), 1e-15 * b.norm() * beam.parameters().P);
}

// Eqs. (5.91)-(5.94) as printed, for L = 120 m.
double printed_position(BeamScenario sc, double t) {
  const double L = 120;
  switch (sc) {
    case BeamScenario::accelerating: return std::min(L, 5.0 / 6.0 * t * t);
    case BeamScenario::constant_speed: return std::min(L, 13.0 * t);
    case BeamScenario::decelerating_stop: return t < 10 ? 12 * t - 0.6 * t * t : L / 2;
    case BeamScenario::stop_and_go:
      if (t < 10) return 12 * t - 0.6 * t * t;
      if (t < 11) return L / 2;
      return std::min(L, L / 2 + 0.6 * (t - 11) * (t - 11));
  }
  return 0;
}

TEST(BeamLoadMotion, ThesisScenariosFollowEquations591To594) {
  const double vcrit = BeamParameters<double>().critical_speed();
  const double leave[4] = {12.0, 120.0 / 13.0, std::numeric_limits<double>::infinity(), 21.0};
  const double horizon[4] = {12.0, 120.0 / 13.0, 25.0, 30.0};
  const auto table = adastab::plants::beam_thesis_table_5_13();
  int idx = 0;
  for (BeamScenario sc : adastab::plants::all_beam_scenarios()) {
    const auto m = LoadMotion<double>::thesis(sc);
    EXPECT_EQ(m.name(), adastab::plants::to_string(sc));
    EXPECT_EQ(adastab::plants::beam_scenario_from_string(m.name()), sc);
    if (std::isinf(leave[idx])) {
      EXPECT_TRUE(std::isinf(m.leave_time())) << m.name();
    } else {
      EXPECT_NEAR(m.leave_time(), leave[idx], 1e-12 * 30) << m.name();
    }
    EXPECT_NEAR(m.horizon(), horizon[idx], 1e-12);
    EXPECT_NEAR(m.horizon(), table[idx].horizon_s, 0.005);  // 9.2308 printed as 9.23
    EXPECT_NEAR(m.max_speed() / vcrit, table[idx].max_speed_over_critical, 0.005) << m.name();
    if (!std::isnan(table[idx].movement_duration_s)) {
      EXPECT_NEAR(m.leave_time(), table[idx].movement_duration_s, 0.005);
    }
    for (int i = 0; i <= 3000; ++i) {
      const double t = 0.01 * i;
      EXPECT_NEAR(m.position(t), printed_position(sc, t), 1e-9) << m.name() << " t = " << t;
      // speed = ds/dt by central difference (away from the kinks)
      bool near_break = t < 1e-3;
      for (double b : m.breakpoints()) near_break = near_break || std::abs(t - b) < 2e-3;
      if (!near_break) {
        const double fd = (printed_position(sc, t + 1e-4) - printed_position(sc, t - 1e-4)) / 2e-4;
        EXPECT_NEAR(m.speed(t), fd, 1e-6) << m.name() << " t = " << t;
      }
      EXPECT_GE(m.speed(t), 0.0);
      EXPECT_EQ(m.on_beam(t), t < m.leave_time());
    }
    // Continuity of position and speed at every breakpoint.
    for (double b : m.breakpoints()) {
      EXPECT_NEAR(m.position(b - 1e-9), m.position(b + 1e-9), 1e-6) << m.name() << " at " << b;
      if (b < m.leave_time()) {
        EXPECT_NEAR(m.speed(b - 1e-9), m.speed(b + 1e-9), 1e-6);
      }
    }
    std::printf("%-18s leave %8.4f s  T_f %7.4f s  v_max %6.3f m/s = %.3f v_crit\n", m.name().c_str(),
                m.leave_time(), m.horizon(), m.max_speed(), m.max_speed() / vcrit);
    ++idx;
  }
  // Where the motions stop: scenario 3 rests at L/2 from 10 s on; scenario 4
  // dwells there during [10, 11) s.
  const auto m3 = LoadMotion<double>::thesis(BeamScenario::decelerating_stop);
  EXPECT_NEAR(m3.position(10.0), 60.0, 1e-12);
  EXPECT_EQ(m3.speed(17.0), 0.0);
  EXPECT_TRUE(m3.on_beam(25.0));
  const auto m4 = LoadMotion<double>::thesis(BeamScenario::stop_and_go);
  EXPECT_EQ(m4.speed(10.5), 0.0);
  EXPECT_NEAR(m4.acceleration(15.0), 1.2, 1e-12);
  EXPECT_EQ(m4.position(25.0), 120.0);
  EXPECT_EQ(m4.speed(25.0), 0.0);
  EXPECT_FALSE(m4.on_beam(21.0));
}

TEST(BeamThesisTables, AveragesMatchTheRows) {
  const auto rows = adastab::plants::beam_thesis_table_5_14();
  double p = 0, a = 0;
  for (const auto& r : rows) {
    p += r.passive / 4;
    a += r.adaptive / 4;
    EXPECT_EQ(r.optimal, 1.0);
  }
  const auto avg = adastab::plants::beam_thesis_table_5_14_average();
  EXPECT_NEAR(p, avg.passive, 5e-4);
  EXPECT_NEAR(a, avg.adaptive, 5e-4);
}

TEST(BeamMovingLoad, BadParametersNameTheField) {
  auto with = [](auto change) {
    BeamParameters<double> p;
    change(p);
    return [p] { BeamMovingLoad<double> b(p); };
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_invalid("BeamParameters::mu", with([](auto& p) { p.mu = 0; }));
  expect_invalid("BeamParameters::EI", with([](auto& p) { p.EI = -1; }));
  expect_invalid("BeamParameters::L", with([nan](auto& p) { p.L = nan; }));
  expect_invalid("BeamParameters::P", with([](auto& p) { p.P = std::numeric_limits<double>::infinity(); }));
  expect_invalid("BeamParameters::support_stiffness_ratio", with([](auto& p) { p.support_stiffness_ratio = -0.1; }));
  expect_invalid("BeamParameters::c_min", with([](auto& p) { p.c_min = -1; }));
  expect_invalid("BeamParameters::c_max", with([](auto& p) { p.c_max = p.c_min; }));
  expect_invalid("BeamParameters::structural_damping_ratio", with([](auto& p) { p.structural_damping_ratio = -1; }));
  expect_invalid("BeamParameters::modes", with([](auto& p) { p.modes = 0; }));
  expect_invalid("BeamParameters::support_fractions", with([](auto& p) { p.support_fractions.clear(); }));
  expect_invalid("BeamParameters::support_fractions", with([](auto& p) { p.support_fractions[2] = 1.0; }));
  expect_invalid("BeamParameters::support_fractions", with([](auto& p) { p.support_fractions[0] = 0.0; }));

  const BeamMovingLoad<double> beam;
  EXPECT_THROW(beam.state_matrix(Vec::Zero(3)), adastab::DimensionError);
  EXPECT_THROW(beam.running_cost(Vec::Zero(9)), adastab::DimensionError);
  expect_invalid("u", [&] { beam.state_matrix(Vec::Constant(4, nan)); });
  expect_invalid("s", [&] { beam.load_input(nan); });
  expect_invalid("j", [&] { beam.G(4); });
  expect_invalid("scenario", [] { adastab::plants::beam_scenario_from_string("braking"); });
}

TEST(BeamLoadMotion, BadMotionsAreRejected) {
  using Seg = adastab::plants::LoadSegment<double>;
  auto make = [](std::vector<Seg> s, double L = 120, double T = 10) {
    return [=] { LoadMotion<double> m("x", s, L, T); };
  };
  expect_invalid("L", make({{0, 0, 1, 0}}, 0));
  expect_invalid("horizon", make({{0, 0, 1, 0}}, 120, -1));
  expect_invalid("segments", make({}));
  expect_invalid("segments", make({{1, 0, 1, 0}}));                 // does not start at 0
  expect_invalid("segments", make({{0, -5, 1, 0}}));                // starts before the beam
  expect_invalid("segments", make({{0, 0, 1, 0}, {5, 7, 1, 0}}));   // jump in position
  expect_invalid("segments", make({{0, 0, 1, 0}, {0, 0, 1, 0}}));   // not increasing
  expect_invalid("segments", make({{0, 0, 1, -1}}));                // would reverse
  expect_invalid("segments", make({{0, 0, 1, -1}, {5, 2.5, 0, 0}}));  // reverses before 5 s
  expect_invalid("segments", make({{0, 0, -1, 0}}));
  const auto ok = LoadMotion<double>::thesis(BeamScenario::accelerating);
  expect_invalid("t", [&] { ok.position(-1.0); });
  expect_invalid("t", [&] { ok.position(std::numeric_limits<double>::quiet_NaN()); });
  expect_invalid("L", [] { LoadMotion<double>::thesis(BeamScenario::stop_and_go, -1.0); });
}

}  // namespace
