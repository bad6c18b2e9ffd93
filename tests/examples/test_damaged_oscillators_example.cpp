// The damaged-oscillators study (examples/damaged_oscillators, thesis Sec. 5.4)
// run through its study functions, with assertions on the physics against
// oracles computed here:
//  * the policy-iteration gain converges to the LQR gain of the damaged plant
//    (CARE solved here from the stable invariant subspace of the Hamiltonian);
//  * the LQR of the undamaged plant destabilises the damaged one (eigenvalues
//    of A(k3') - B K) and its post-damage cost matches the Lyapunov identity
//    J = x0'X x0 - x(T)'X x(T) (X from a Kronecker solve) up to the effect of
//    the zero-order hold;
//  * policy iteration detects the change within two adaptation periods and
//    cuts the post-damage cost by >= 90 %;
//  * the --json summary carries the names scripts rely on;
//  * bad settings are rejected (UsageError), a diverging run stops with its
//    partial record.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unsupported/Eigen/MatrixFunctions>

#include "common/oscillators_study.hpp"

namespace {

using namespace adastab_examples;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

Mat oscillators_A(double k3) {
  Mat A = Mat::Zero(4, 4);
  A(0, 2) = A(1, 3) = 1;
  A(2, 0) = -2, A(2, 1) = 1;        // m1 = k1 = k2 = 1
  A(3, 0) = 1, A(3, 1) = -(1 + k3);
  return A;
}
Mat oscillators_B() {
  Mat B = Mat::Zero(4, 1);
  B(3, 0) = 1;
  return B;
}

// CARE gain (Q = I, R = 1) from the stable eigenvectors of the Hamiltonian.
Mat hamiltonian_lqr(const Mat& A, const Mat& B) {
  const int n = 4;
  Mat H(2 * n, 2 * n);
  H << A, -B * B.transpose(), -Mat::Identity(n, n), -A.transpose();
  Eigen::EigenSolver<Mat> es(H);
  Eigen::MatrixXcd U(2 * n, n);
  int c = 0;
  for (int i = 0; i < 2 * n; ++i)
    if (es.eigenvalues()(i).real() < 0) U.col(c++) = es.eigenvectors().col(i);
  EXPECT_EQ(c, n);
  const Eigen::MatrixXcd P = U.bottomRows(n) * U.topRows(n).inverse();
  return B.transpose() * P.real();
}

// X with Acl'X + X Acl = -W (Kronecker), then J over [0, T] from x0.
double lyapunov_cost(const Mat& Acl, const Mat& W, const Vec& x0, double T) {
  const int n = 4;
  Mat Kr = Mat::Zero(n * n, n * n);
  const Mat I = Mat::Identity(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Kr.block(i * n, j * n, n, n) += Acl(j, i) * I;
      if (i == j) Kr.block(i * n, j * n, n, n) += Acl.transpose();
    }
  const Mat mW = -W;
  const Vec xv = Kr.fullPivLu().solve(Eigen::Map<const Vec>(mW.data(), n * n));
  const Mat X = Eigen::Map<const Mat>(xv.data(), n, n);
  const Vec xT = (Acl * T).exp() * x0;
  return x0.dot(X * x0) - xT.dot(X * xT);
}

oscillators::Settings fast_thesis_settings() {
  oscillators::Settings s;  // Table 5.15 scenario, thesis PI timing
  s.substeps = 20;          // 8.25 ms samples: fast, ZOH effect < 1 %
  return s;
}

TEST(DamagedOscillatorsExample, PolicyIterationLearnsTheDamagedPlantsLqrGain) {
  const auto s = fast_thesis_settings();
  const auto pi = oscillators::run("policy_iteration", s);
  ASSERT_EQ(pi.status, "ok");
  const Mat K_nominal = hamiltonian_lqr(oscillators_A(30), oscillators_B());
  const Mat K_damaged = hamiltonian_lqr(oscillators_A(0.3), oscillators_B());
  const double e_before = (pi.gain_at_damage - K_nominal.row(0)).norm() / K_nominal.norm();
  const double e_after = (pi.final_gain - K_damaged.row(0)).norm() / K_damaged.norm();
  std::printf("PI: gain error before Ts %.3g, after %.3g; detected %.3g s after Ts; J_after %.5g\n", e_before,
              e_after, pi.detection_time_s(), pi.J_after);
  EXPECT_LT(e_before, 1e-2);
  EXPECT_LT(e_after, 1e-3);
  // Detection within two adaptation periods of the damage (the interval that
  // straddles Ts, or the next one).
  EXPECT_GE(pi.detection_time_s(), 0.0);
  EXPECT_LE(pi.detection_time_s(), 2 * s.h + 1e-9);
  EXPECT_TRUE(std::isfinite(pi.converged_after_s));
  // The learned law stabilises the damaged plant.
  const Eigen::VectorXcd ev = (oscillators_A(0.3) - oscillators_B() * pi.final_gain).eigenvalues();
  EXPECT_LT(ev.real().maxCoeff(), 0.0);
}

TEST(DamagedOscillatorsExample, LqrDestabilisesAndPolicyIterationCutsThePostDamageCost) {
  const auto s = fast_thesis_settings();
  const auto lqr = oscillators::run("lqr", s);
  const auto pi = oscillators::run("policy_iteration", s);
  ASSERT_EQ(lqr.status, "ok");  // slow divergence is physics, not a failure
  const Mat K = hamiltonian_lqr(oscillators_A(30), oscillators_B());
  const Mat Acl = oscillators_A(0.3) - oscillators_B() * K;
  const Eigen::VectorXcd ev = Acl.eigenvalues();
  EXPECT_GT(ev.real().maxCoeff(), 0.04);  // 0.049 1/s
  EXPECT_FALSE(lqr.note.empty());
  EXPECT_GT(lqr.final_state_norm, 0.05);   // grew beyond ||x0||
  Vec x0 = Vec::Zero(4);
  x0(0) = 0.05;
  const double J_cont = lyapunov_cost(Acl, Mat::Identity(4, 4) + K.transpose() * K, x0, 30.0);
  std::printf("LQR: J_after sampled %.6g, continuous law %.6g (thesis 0.6679); PI J_after %.5g, cut %.2f %%\n",
              lqr.J_after, J_cont, pi.J_after, 100 * (1 - pi.J_after / lqr.J_after));
  EXPECT_NEAR(J_cont, 0.6679, 0.002);
  EXPECT_NEAR(lqr.J_after / J_cont, 1.0, 0.02);  // ZOH at 8.25 ms
  EXPECT_NEAR(lqr.J_after_continuous, J_cont, 1e-6 * J_cont);
  EXPECT_LT(pi.J_after, 0.1 * lqr.J_after);      // >= 90 % cut
  // Before the damage the LQR designed for that plant is the better one.
  EXPECT_LT(lqr.J_before, pi.J_before);
}

TEST(DamagedOscillatorsExample, JsonSummaryCarriesTheFixedNames) {
  auto s = fast_thesis_settings();
  s.Ts = 15, s.T_end = 30;
  std::vector<adastab_examples::Run> runs;
  for (const auto& c : oscillators::controller_names()) runs.push_back(oscillators::to_run(oscillators::run(c, s)));
  const auto path = (std::filesystem::temp_directory_path() / "adastab_osc_test.json").string();
  write_json_summary(path, "damaged_oscillators", runs, s.to_json());
  std::ifstream f(path);
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["plant"], "damaged_oscillators");
  ASSERT_EQ(j["runs"].size(), 2u);
  for (const auto& r : j["runs"]) {
    EXPECT_EQ(r["scenario"], "stiffness_loss");
    for (const char* m : {"J_before", "J_after", "detection_time_s", "update_time_mean_us", "update_time_max_us"})
      EXPECT_TRUE(r["metrics"].contains(m)) << m;
    EXPECT_GT(r["metrics"]["update_time_max_us"].get<double>(), 0.0);
  }
  EXPECT_EQ(j["runs"][0]["controller"], "policy_iteration");
  EXPECT_TRUE(j["runs"][0]["metrics"]["detection_time_s"].is_number());
  EXPECT_TRUE(j["runs"][1]["metrics"]["detection_time_s"].is_null());  // the LQR detects nothing
  std::filesystem::remove(path);
}

TEST(DamagedOscillatorsExample, DivergingRunStopsWithPartialResults) {
  auto s = fast_thesis_settings();
  s.T_end = 1000;
  s.divergence_threshold = 10;  // ||x||_inf = 10 m: e^{0.049 t} x 0.05 reaches it after ~110 s
  const auto lqr = oscillators::run("lqr", s);
  EXPECT_NE(lqr.status, "ok");
  EXPECT_EQ(lqr.sim.status, adastab::simulate::SimulationStatus::Diverged);
  EXPECT_GT(lqr.sim.stop_time, 60.0);
  EXPECT_LT(lqr.sim.stop_time, 1000.0);
  EXPECT_TRUE(std::isfinite(lqr.J_after));
  EXPECT_TRUE(lqr.sim.record.table().allFinite());
}

TEST(DamagedOscillatorsExample, BadSettingsAreRejected) {
  auto bad = [](auto mutate) {
    auto s = fast_thesis_settings();
    mutate(s);
    EXPECT_THROW(s.validate(), UsageError);
  };
  bad([](auto& s) { s.h = 0; });
  bad([](auto& s) { s.h = -1; });
  bad([](auto& s) { s.measurements = 9; });
  bad([](auto& s) { s.substeps = 0; });
  bad([](auto& s) { s.T_end = s.Ts; });
  bad([](auto& s) { s.Ts = -1; });
  bad([](auto& s) { s.k3_damaged = -0.1; });
  bad([](auto& s) { s.eps_start = s.eps_stop; });
  EXPECT_THROW(oscillators::run("nope", fast_thesis_settings()), UsageError);
  EXPECT_THROW(select_names("lqr,foo", oscillators::controller_names(), "controller"), UsageError);
}

}  // namespace
