// Tests of the drill-string study (examples/common/drill_string_study.hpp, the
// logic of the `drill_string` example binary, thesis Sec. 5.1) on short runs.
//
// Oracles:
//  * constant voltage u = u_d: E_u = u_d^2 / R_DC T in closed form, and J_x
//    against an independent fixed-step RK4 integration of the PHYSICAL model
//    (rhs_physical, Eq. (5.4)) with the error computed from x_d(t) (Eq. (5.13)):
//    checks the engine wiring (error coordinates, noise/phase handling, CVODE,
//    the cost integrals) against a second integrator in other coordinates;
//  * a sweep point under the constant-gain LQR: the exact steady-state
//    sampled-data response (z I - (E11 - Bd K))^-1 E12 W of the plant
//    augmented with the sinusoid's oscillator, from one matrix exponential;
//  * physics of the thesis' claims (Sec. 5.1, Figs. 5.10-5.11): after the
//    friction switch the LQG does not settle while the adaptive controller
//    does, and has the smaller J_x;
//  * bad input: every documented UsageError; a divergence threshold that is
//    crossed stops the run with a message and keeps the partial record.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "adastab/baseline/lqr.hpp"
#include "adastab/discretize/zoh.hpp"
#include "common/drill_string_study.hpp"

namespace {

using namespace adastab_examples;
using namespace adastab_examples::drill;

Settings short_settings(double duration) {
  Settings s;
  s.duration = duration;
  s.show_progress = false;
  return s;
}

TEST(DrillStringExample, ConstantVoltageMatchesClosedFormEnergyAndRk4OfThePhysicalModel) {
  const double T = 1.0;
  const RunResult r = run("single_friction", "constant_voltage", short_settings(T));
  ASSERT_EQ(r.status, "ok");
  const auto sc = make_scenario("single_friction", short_settings(T));
  DsPlant plant(adastab::plants::DrillStringParameters<double>(), sc);
  // E_u = int (u_d + 0)^2 / R_DC dt, exactly.
  const double Eu = plant.u_d() * plant.u_d() / plant.parameters().R_dc * T;
  EXPECT_NEAR(r.metrics.at("E_u"), Eu, 1e-9 * Eu);
  EXPECT_NEAR(plant.u_d(), 68.8505, 1e-4);

  // RK4 on x' = A x + B u_d + Bz T_F(phi3') from x(0) = 0; J_x = int (x - x_d)'Q(x - x_d).
  // The stick band (slope ~2e6) needs h < 2.78 / 2.6e6 s: 5e-7 s.
  const double dt = 5e-7;
  const long steps = static_cast<long>(std::lround(T / dt));
  const Mat Q = plant.metric_weights().Q_x;
  Vec x = Vec::Zero(9), k1(9), k2(9), k3(9), k4(9), tmp(9);
  auto cost_rate = [&](double t, const Vec& xx) {
    const Vec e = xx - plant.reference_state(t);
    return e.dot(Q * e);
  };
  double J = 0, c_prev = cost_rate(0, x);
  for (long i = 0; i < steps; ++i) {
    const double t = i * dt;
    plant.rhs_physical(t, x, plant.u_d(), k1);
    tmp = x + 0.5 * dt * k1;
    plant.rhs_physical(t + 0.5 * dt, tmp, plant.u_d(), k2);
    tmp = x + 0.5 * dt * k2;
    plant.rhs_physical(t + 0.5 * dt, tmp, plant.u_d(), k3);
    tmp = x + dt * k3;
    plant.rhs_physical(t + dt, tmp, plant.u_d(), k4);
    x += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    const double c = cost_rate(t + dt, x);
    J += 0.5 * dt * (c_prev + c);  // trapezoid: O(dt^2) ~ 1e-12 relative here
    c_prev = c;
  }
  const double Jx = r.metrics.at("J_x");
  std::printf("constant voltage, 1 s: J_x engine %.10g, RK4 %.10g (rel. diff %.2e); E_u %.10g J\n", Jx, J,
              std::abs(Jx - J) / J, r.metrics.at("E_u"));
  // The study's tolerances (1e-10 / 1e-12): RK4 agreement to 1e-9 measured.
  EXPECT_NEAR(Jx, J, 1e-7 * J);
  // The engine's default tolerances (1e-8 / 1e-10) miss the breakaway instant
  // slightly: 1.1e-4 measured (documented in docs/reproduction_drill_string.md).
  Settings loose = short_settings(T);
  loose.rtol = 1e-8, loose.atol = 1e-10;
  const double Jl = run("single_friction", "constant_voltage", loose).metrics.at("J_x");
  std::printf("engine default tolerances: J_x %.10g (rel. diff %.2e)\n", Jl, std::abs(Jl - J) / J);
  EXPECT_NEAR(Jl, J, 3e-4 * J);
  // The final error state as well (engine record vs RK4 mapped to error coordinates).
  const Vec e_rk4 = x - plant.reference_state(T);
  const Vec e_eng = r.sim.record.states().row(r.sim.record.size() - 1).transpose();
  EXPECT_LT((e_eng - e_rk4).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, e_rk4.cwiseAbs().maxCoeff()));
}

TEST(DrillStringExample, LqrSweepPointMatchesTheExactSampledDataFrequencyResponse) {
  Settings s = short_settings(0);
  s.sweep_settle_min = 20;  // slowest closed-loop pole ~ e^-1 per second: transient < 1e-8
  s.sweep_amplitude = 1;
  for (double f : {0.5, 3.0}) {
    const SweepPoint p = run_sweep_point(f, "lqr", s);
    ASSERT_EQ(p.status, "ok");
    // Oracle: xi = [x; w], w = [sin wt, cos wt], w' = Omega w, torque = a w_1.
    const auto sc = adastab::plants::spectral_sweep_scenario(s.sweep(), f);
    DsPlant plant(adastab::plants::DrillStringParameters<double>(), sc);
    const double om = 2 * M_PI * f, h = s.h;
    Mat Aa = Mat::Zero(11, 11);
    Aa.topLeftCorner(9, 9) = plant.A();
    Aa.block(0, 9, 9, 1) = s.sweep_amplitude * plant.Bz();
    Aa(9, 10) = om;
    Aa(10, 9) = -om;
    Mat Ba = Mat::Zero(11, 1);
    Ba.topRows(9) = plant.B();
    const auto d = adastab::discretize::zoh(Aa, Ba, h);
    const Mat E11 = d.Ad.topLeftCorner(9, 9), E12 = d.Ad.block(0, 9, 9, 2), Bd = d.Bd.topRows(9);
    const auto design = adastab::plants::thesis_design<double>(1);
    const auto lqr = adastab::baseline::lqr_gain(E11, Bd, design.Q, design.R, adastab::baseline::LqrOptions<double>());
    using C = std::complex<double>;
    const Eigen::MatrixXcd Acl = (E11 - Bd * lqr.K).cast<C>();
    const C z = std::exp(C(0, om * h));
    Eigen::VectorXcd W(2);
    W << C(0, -1), C(1, 0);  // sin = Re(-j e^{j theta}), cos = Re(e^{j theta})
    const Eigen::VectorXcd X =
        (z * Eigen::MatrixXcd::Identity(9, 9) - Acl).partialPivLu().solve(E12.cast<C>() * W);
    for (int i = 0; i < 8; ++i) {
      const double exact = std::abs(X(i));
      std::printf("f = %.1f Hz state %d: amplitude %.8g, exact %.8g\n", f, i, p.amplitude(i), exact);
      EXPECT_NEAR(p.amplitude(i), exact, 1e-5 * exact + 1e-12) << "f = " << f << ", state " << i;
    }
  }
}

TEST(DrillStringExample, AfterTheFrictionSwitchLqgDoesNotSettleAndTheAdaptiveControllerDoes) {
  Settings s = short_settings(5.0);  // switch at 1 s, 4 s after it
  s.tail_window = 1.0;
  const RunResult a = run("switched_friction", "ar_lqr_finite", s);
  const RunResult l = run("switched_friction", "lqg", s);
  ASSERT_EQ(a.status, "ok");
  ASSERT_EQ(l.status, "ok");
  const auto& ma = a.metrics;
  const auto& ml = l.metrics;
  std::printf("switched friction 5 s: J_x AR-LQR %.4g LQG %.4g; J_x over the last 1 s: %.3g / %.3g; "
              "peak-to-peak eps_phi3: %.3g / %.3g rad\n",
              ma.at("J_x"), ml.at("J_x"), ma.at("J_x_tail"), ml.at("J_x_tail"), ma.at("peak_to_peak_eps_phi3_rad"),
              ml.at("peak_to_peak_eps_phi3_rad"));
  // Same friction before the switch: both controllers have J_x(1 s) of the same size (thesis: similar).
  EXPECT_GT(ma.at("J_x_at_switch"), 0.5 * ml.at("J_x_at_switch"));
  EXPECT_LT(ma.at("J_x_at_switch"), 1.5 * ml.at("J_x_at_switch"));
  EXPECT_LT(ma.at("J_x"), ml.at("J_x"));
  // LQG: undamped oscillation (Fig. 5.11): the cost keeps growing, the angles swing.
  EXPECT_GT(ml.at("J_x_tail"), 1.0);
  EXPECT_GT(ml.at("peak_to_peak_eps_phi3_rad"), 0.1);
  EXPECT_TRUE(std::isnan(ml.at("settling_time_s")));
  // Adaptive: settled (tail cost 3 orders below the LQG's, small swing).
  EXPECT_LT(ma.at("J_x_tail"), 1e-3 * ml.at("J_x_tail"));
  EXPECT_LT(ma.at("peak_to_peak_eps_phi3_rad"), 0.05);
  // Every run reports the metric names.
  for (const auto* m : {&ma, &ml})
    for (const char* k : {"J_x", "E_u", "update_time_mean_us", "update_time_max_us"}) {
      ASSERT_TRUE(m->count(k)) << k;
      EXPECT_TRUE(std::isfinite(m->at(k))) << k;
    }
  EXPECT_GT(ma.at("update_time_mean_us"), 0.0);
  // E_u with the absolute voltage is near u_d^2 / R_DC T (the transient adds a few %).
  const double base = a.u_d * a.u_d / 0.472 * 5.0;
  EXPECT_GT(ma.at("E_u"), 0.95 * base);
  EXPECT_LT(ma.at("E_u"), 1.2 * base);
}

TEST(DrillStringExample, WithTheDefaultSensorNoiseTheSingleFrictionResultDoesNotDependOnTheTolerances) {
  // Settings::z_noise_std (1e-6 N m) keeps the AR regression of the decayed
  // friction signal well posed: J_x over the whole 8 s must be a converged
  // number (with exact measurements it is not: docs/reproduction_drill_string.md).
  Settings a = short_settings(0), b = short_settings(0);
  b.rtol = 1e-8, b.atol = 1e-10;
  const RunResult ra = run("single_friction", "ar_lqr_finite", a);
  const RunResult rb = run("single_friction", "ar_lqr_finite", b);
  std::printf("single friction AR-LQR J_x: rtol 1e-10 %.8g, rtol 1e-8 %.8g; max rho(A_z) %.6g / %.6g\n",
              ra.metrics.at("J_x"), rb.metrics.at("J_x"), ra.metrics.at("max_rho_Az"), rb.metrics.at("max_rho_Az"));
  EXPECT_NEAR(ra.metrics.at("J_x"), rb.metrics.at("J_x"), 1e-3 * ra.metrics.at("J_x"));
  EXPECT_LT(ra.metrics.at("max_rho_Az"), 1.0);
  EXPECT_TRUE(std::isnan(ra.metrics.at("t_unstable_model_s")));
  EXPECT_EQ(ra.metrics.at("saturated_updates"), 1.0);  // only the start (u_max)
}

// The overrides of the printed switched_friction data (--c-v2, --switch-time,
// --lqg-V) act where they should and nowhere else: causality (a change of the
// second stage cannot alter anything before the switch), the switch instant
// itself, and the LQG's dependence on V / W only.
TEST(DrillStringExample, PrintedDataOverridesActOnlyWhereTheyShould) {
  Settings s = short_settings(1.5);
  const RunResult base = run("switched_friction", "lqg", s);
  ASSERT_EQ(base.status, "ok");
  EXPECT_DOUBLE_EQ(base.switch_time, 1.0);
  const RunResult steeper = run("switched_friction", "lqg", with_parameter(s, "c_v2", 0.1));
  ASSERT_EQ(steeper.status, "ok");
  EXPECT_EQ(steeper.metrics.at("J_x_at_switch"), base.metrics.at("J_x_at_switch"));
  EXPECT_GT(std::abs(steeper.metrics.at("J_x") - base.metrics.at("J_x")), 1e-6 * base.metrics.at("J_x"));
  const RunResult early = run("switched_friction", "lqg", with_parameter(s, "switch_time", 0.7));
  EXPECT_DOUBLE_EQ(early.switch_time, 0.7);
  // V = 55 I with W = 1 and V = 5.5 I with W = 0.1 are the same filter.
  const RunResult v = run("switched_friction", "lqg", with_parameter(s, "lqg_V", 55.0));
  const RunResult w = run("switched_friction", "lqg", with_parameter(s, "lqg_W", 0.1));
  EXPECT_NEAR(v.metrics.at("J_x"), w.metrics.at("J_x"), 1e-9 * v.metrics.at("J_x"));
  EXPECT_GT(std::abs(v.metrics.at("J_x") - base.metrics.at("J_x")), 1e-6 * base.metrics.at("J_x"));
  EXPECT_THROW(with_parameter(s, "c_v3", 1.0), UsageError);
  EXPECT_THROW(with_parameter(s, "c_v2", -1.0), UsageError);
  EXPECT_THROW(with_parameter(s, "switch_time", std::nan("")), UsageError);
}

TEST(DrillStringExample, CsvAndJsonCarryTheDocumentedColumnsAndNames) {
  const RunResult r = run("two_frictions", "ar_lqr_finite", short_settings(0.5));
  ASSERT_EQ(r.status, "ok");
  const auto dir = std::filesystem::temp_directory_path() / "adastab_test_drill_string_example";
  std::filesystem::create_directories(dir);
  const std::string csv = (dir / "run.csv").string(), json = (dir / "run.json").string();
  write_csv(csv, r, 1);
  std::ifstream f(csv);
  std::string header, line;
  std::getline(f, header);
  EXPECT_EQ(header,
            "t,eps_phi0,eps_phi1,eps_phi2,eps_phi3,eps_w0,eps_w1,eps_w2,eps_w3,eps_TD,u_eps,u,T_eps_T2,T_eps_T1,"
            "noise_T2,noise_T1,J_x,E_u,fallback,saturated,ar_order,ar_order_1,ar_order_2,rho_z,rho_cl,alpha,fallback_reason,faults,deadline_missed");
  long rows = 0;
  while (std::getline(f, line)) ++rows;
  EXPECT_EQ(rows, r.sim.record.size());
  EXPECT_EQ(rows, 101);  // 0.5 s / 5 ms + 1
  write_json_summary(json, "drill_string", {to_run(r)});
  std::ifstream jf(json);
  const auto j = nlohmann::json::parse(jf);
  EXPECT_EQ(j["plant"], "drill_string");
  EXPECT_EQ(j["runs"][0]["scenario"], "two_frictions");
  EXPECT_EQ(j["runs"][0]["controller"], "ar_lqr_finite");
  for (const char* k : {"J_x", "E_u", "update_time_mean_us", "update_time_max_us"})
    EXPECT_TRUE(j["runs"][0]["metrics"].contains(k)) << k;
  std::filesystem::remove_all(dir);
}

TEST(DrillStringExample, ADivergingRunStopsWithAMessageAndKeepsThePartialRecord) {
  Settings s = short_settings(2.0);
  s.divergence_threshold = 5.0;  // ||eps||_inf starts at 10 rad/s: stops at once
  const RunResult r = run("single_friction", "lqg", s);
  EXPECT_NE(r.status, "ok");
  EXPECT_NE(r.status.find("diverged"), std::string::npos) << r.status;
  EXPECT_NE(r.status.find("threshold"), std::string::npos) << r.status;
  EXPECT_GE(r.sim.record.size(), 1);
  EXPECT_LT(r.sim.stop_time, 2.0);
  EXPECT_TRUE(std::isfinite(r.metrics.at("J_x")));
  EXPECT_TRUE(std::isnan(r.metrics.at("settling_time_s")));
}

TEST(DrillStringExample, BadInputIsAUsageError) {
  auto bad = [](auto&& mutate) {
    Settings s;
    mutate(s);
    return s;
  };
  EXPECT_THROW(bad([](Settings& s) { s.h = 0; }).validate(), UsageError);
  EXPECT_THROW(bad([](Settings& s) { s.h = -0.005; }).validate(), UsageError);
  EXPECT_THROW(bad([](Settings& s) { s.S = 3; }).validate(), UsageError);  // < n_max + 1
  EXPECT_THROW(bad([](Settings& s) { s.S = 30; }).validate(), UsageError);  // < S_min
  EXPECT_THROW(bad([](Settings& s) { s.S_min = 6; }).validate(), UsageError);  // < 2 n_max + 1
  EXPECT_THROW(bad([](Settings& s) { s.horizon = 0; }).validate(), UsageError);
  EXPECT_THROW(bad([](Settings& s) { s.horizon = -5; }).validate(), UsageError);
  EXPECT_THROW(bad([](Settings& s) { s.duration = -1; }).validate(), UsageError);
  EXPECT_THROW(bad([](Settings& s) { s.n_max = 0; }).validate(), UsageError);
  EXPECT_THROW(bad([](Settings& s) { s.noise_hold = 0.0075; }).validate(), UsageError);  // not k h
  EXPECT_THROW(bad([](Settings& s) { s.beta = 1; }).validate(), UsageError);
  EXPECT_NO_THROW(Settings().validate());
  EXPECT_NO_THROW(bad([](Settings& s) { s.S = 40; }).validate());
  const Settings s;
  EXPECT_THROW(make_scenario("single_fiction", s), UsageError);
  EXPECT_THROW(make_scenario("all", s), UsageError);
  DsPlant plant(adastab::plants::DrillStringParameters<double>(), make_scenario("single_friction", s));
  EXPECT_THROW(make_controller("lqr_finite", plant, s), UsageError);
  EXPECT_THROW(select_names("ar_lqr_finite,lgq", controller_names(), "controller"), UsageError);
  EXPECT_EQ(select_names("all", scenario_names(), "scenario").size(), 5u);
  // An output folder below a regular file cannot be created.
  const auto file = std::filesystem::temp_directory_path() / "adastab_drill_string_not_a_dir";
  { std::ofstream(file.string()) << "x"; }
  EXPECT_THROW(prepare_output_dir((file / "out").string()), UsageError);
  std::filesystem::remove(file);
}

}  // namespace
