// The beam-under-a-moving-load study (examples/beam_moving_load, thesis
// Sec. 5.3) run through its study functions on a short setting (constant
// speed, coarse open-loop grid), with assertions on the physics:
//  * the engine's J of the passive beam equals an independent brute-force
//    integration (classical RK4 on the modal equations (5.71) written out
//    here, trapezoidal cost) of the same beam and load;
//  * passive damping never beats the open-loop optimum; the adaptive law
//    (Lyapunov switching, u0* = 1) beats passive damping (Theorem 3.5's
//    bound) and comes within 1.3 of the optimum (Table 5.14: 1.07-1.19);
//  * the --json summary carries the names scripts rely on;
//  * bad settings are rejected; the equidistant supports of docs/interpretations.md#beam-support-positions
//    leave mode 5 undamped and the switching law refuses the plant.
#include <gtest/gtest.h>

#include <limits>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "common/beam_study.hpp"

namespace {

using namespace adastab_examples;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

beam::Settings quick_settings() {
  beam::Settings s;  // defaults: h = 0.05 s, alpha margin 0.1, u0* = 1
  s.ol_h = 0.4;
  s.ol_max_evaluations = 60;
  return s;
}

// Eq. (5.71) for u = 1 (all dampers at c_max), Table 5.12, supports 0.205 j L,
// load at 13 m/s, integrated by RK4; J = int (2/L) sum V_l^2 dt.
double brute_force_passive_cost(double T, int steps) {
  const int n = 5;
  const double mu = 1.38e3, EI = 616e6, L = 120, P = 5000 * 9.81, cmax = 8e5;
  const double k = 0.05 * 48 * EI / (L * L * L), pi = std::acos(-1.0);
  const double a[4] = {0.205 * L, 0.41 * L, 0.615 * L, 0.82 * L};
  Mat K = Mat::Zero(n, n), C = Mat::Zero(n, n);
  for (int p = 1; p <= n; ++p) K(p - 1, p - 1) = EI * std::pow(pi / L, 4) * std::pow(p, 4);
  for (int j = 0; j < 4; ++j)
    for (int p = 1; p <= n; ++p)
      for (int l = 1; l <= n; ++l) {
        const double g = std::sin(a[j] * l * pi / L) * std::sin(a[j] * p * pi / L);
        K(p - 1, l - 1) += 2 / L * k * g;
        C(p - 1, l - 1) += 2 / L * cmax * g;
      }
  auto rhs = [&](double t, const Vec& x) {
    Vec d(2 * n);
    d.head(n) = x.tail(n);
    Vec f = Vec::Zero(n);
    const double s = std::min(13 * t, L);
    if (s < L)
      for (int p = 1; p <= n; ++p) f(p - 1) = -P * std::sin(p * pi * s / L);
    d.tail(n) = (f - K * x.head(n) - C * x.tail(n)) / mu;
    return d;
  };
  const double dt = T / steps;
  Vec x = Vec::Zero(2 * n);
  double J = 0, c_prev = 0;
  for (int i = 0; i < steps; ++i) {
    const double t = i * dt;
    const Vec k1 = rhs(t, x), k2 = rhs(t + dt / 2, x + dt / 2 * k1), k3 = rhs(t + dt / 2, x + dt / 2 * k2),
              k4 = rhs(t + dt, x + dt * k3);
    x += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    const double c = 2 / L * x.head(n).squaredNorm();
    J += dt / 2 * (c_prev + c);
    c_prev = c;
  }
  return J;
}

TEST(BeamExample, EnginePassiveCostMatchesBruteForceIntegration) {
  const auto s = quick_settings();
  const auto sc = beam::make_scenario("constant_speed", s);
  const auto r = beam::run_controller("passive", sc, s);
  ASSERT_EQ(r.status, "ok");
  // The load leaves at L/13 = T_f: the kink of the forcing sits at the end.
  const double J1 = brute_force_passive_cost(sc.T_f, 20000), J2 = brute_force_passive_cost(sc.T_f, 40000);
  std::printf("passive constant_speed: engine J = %.10g, RK4 J = %.10g (%.10g at twice the step)\n", r.J, J2, J1);
  EXPECT_NEAR(J2, J1, 1e-6 * J2);  // the oracle has converged
  EXPECT_NEAR(r.J, J2, 1e-5 * J2);
}

TEST(BeamExample, AdaptiveBeatsPassiveAndPassiveNeverBeatsTheOptimum) {
  const auto s = quick_settings();
  const auto runs = beam::run_scenario("constant_speed", {"passive", "lyapunov_switching", "open_loop_optimal"}, s);
  ASSERT_EQ(runs.size(), 3u);
  const auto* pa = beam::find(runs, "constant_speed", "passive");
  const auto* ls = beam::find(runs, "constant_speed", "lyapunov_switching");
  const auto* ol = beam::find(runs, "constant_speed", "open_loop_optimal");
  ASSERT_TRUE(pa && ls && ol);
  for (const auto* r : {pa, ls, ol}) EXPECT_EQ(r->status, "ok") << r->controller;
  const double rp = beam::normalised(runs, *pa), rl = beam::normalised(runs, *ls);
  std::printf("constant_speed: passive %.4g, LS %.4g (x J_opt = %.5g; optimiser %s after %d evaluations)\n", rp, rl,
              ol->J, ol->ol.status.c_str(), ol->ol.evaluations);
  EXPECT_GT(pa->J, ol->J);         // passive never beats the open-loop optimum
  EXPECT_GT(rp, 1.5);              // Table 5.14: 2.476
  EXPECT_LT(ls->J, pa->J);         // the adaptive law beats passive damping
  EXPECT_LT(rl, 1.3);              // near-optimal (Table 5.14: 1.071)
  // The optimiser only improves on its start (passive u = 1 is one candidate).
  EXPECT_LE(ol->ol.J_internal, ol->ol.J_start);
  // The replay on the exact load and the optimiser's FOH-sampled load agree.
  EXPECT_NEAR(ol->J / ol->ol.J_internal, 1.0, 0.02);
  // The yardstick from several starts (ol_starts = "all"): one LBFGS run from
  // each candidate (centre, passive u = 1, the adaptive run's averaged control;
  // passive's averaged control is u = 1 again and not run twice); each run
  // ends no worse than it started, and the yardstick is the lowest.
  ASSERT_EQ(ol->ol.starts.size(), 3u);
  double lowest = std::numeric_limits<double>::infinity();
  for (const auto& st : ol->ol.starts) {
    EXPECT_LE(st.J_end, st.J_start) << st.name;
    lowest = std::min(lowest, st.J_end);
  }
  EXPECT_EQ(ol->ol.J_internal, lowest);
  EXPECT_EQ(ol->ol.J_cheapest_start, ol->ol.starts.front().J_end);
  for (const auto& st : ol->ol.starts) EXPECT_GE(st.J_start, ol->ol.starts.front().J_start) << st.name;
  // The one-start yardstick is the same deterministic LBFGS run from the cheapest candidate.
  auto s1 = s;
  s1.ol_starts = "cheapest";
  const auto one = beam::run_scenario("constant_speed", {"passive", "lyapunov_switching", "open_loop_optimal"}, s1);
  const auto* ol1 = beam::find(one, "constant_speed", "open_loop_optimal");
  ASSERT_TRUE(ol1);
  ASSERT_EQ(ol1->ol.starts.size(), 1u);
  EXPECT_EQ(ol1->ol.J_internal, ol->ol.J_cheapest_start);
  EXPECT_GE(ol1->ol.J_internal, ol->ol.J_internal);
  // Semi-active: every control in the box.
  for (const auto* r : {pa, ls, ol}) {
    EXPECT_LE(r->sim.record.inputs().maxCoeff(), 1.0);
    EXPECT_GE(r->sim.record.inputs().minCoeff(), -1.0);
  }
}

TEST(BeamExample, JsonSummaryCarriesTheFixedNames) {
  const auto s = quick_settings();
  const auto runs = beam::run_scenario("accelerating", {"passive", "lyapunov_switching"}, s);
  std::vector<adastab_examples::Run> jr;
  for (const auto& r : runs) jr.push_back(beam::to_run(runs, r));
  const auto path = (std::filesystem::temp_directory_path() / "adastab_beam_test.json").string();
  write_json_summary(path, "beam_moving_load", jr, s.to_json());
  std::ifstream f(path);
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["plant"], "beam_moving_load");
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][0]["controller"], "passive");
  EXPECT_EQ(j["runs"][1]["controller"], "lyapunov_switching");
  for (const auto& r : j["runs"]) {
    EXPECT_EQ(r["scenario"], "accelerating");
    for (const char* m : {"J", "update_time_mean_us", "update_time_max_us"}) EXPECT_TRUE(r["metrics"][m].is_number()) << m;
    EXPECT_TRUE(r["metrics"]["J_normalised"].is_null());  // no optimum in this run
  }
  EXPECT_LT(j["runs"][1]["metrics"]["J"].get<double>(), j["runs"][0]["metrics"]["J"].get<double>());
  std::filesystem::remove(path);
}

TEST(BeamExample, BadSettingsAndTheUndampedFifthMode) {
  auto bad = [](auto mutate) {
    auto s = quick_settings();
    mutate(s);
    EXPECT_THROW(s.validate(), UsageError);
  };
  bad([](auto& s) { s.h = 0; });
  bad([](auto& s) { s.h = -0.1; });
  bad([](auto& s) { s.horizon = -1; });
  bad([](auto& s) { s.alpha_margin = 0; });
  bad([](auto& s) { s.u0 = 1.5; });
  bad([](auto& s) { s.modes = 0; });
  bad([](auto& s) { s.layout = "random"; });
  bad([](auto& s) { s.ol_h = 0; });
  EXPECT_THROW(select_names("passive,bogus", beam::controller_names(), "controller"), UsageError);
  EXPECT_THROW(select_names("decelerating", beam::scenario_names(), "scenario"), UsageError);
  auto s = quick_settings();
  s.layout = "equidistant";  // 0.2 j L: every support on a node of mode 5
  const auto sc = beam::make_scenario("constant_speed", s);
  ASSERT_EQ(sc.beam.modes_at_support_nodes(), std::vector<Eigen::Index>{5});
  EXPECT_THROW(beam::run_controller("lyapunov_switching", sc, s), adastab::NotWellPosedError);
}

}  // namespace
