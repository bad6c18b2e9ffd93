// DiagnosticsRecord (simulate/diagnostics_record.hpp) in the sampled loop:
// a scripted controller whose fallback reason at every update is known (the
// record's codes and shares against the script), the AR-LQR under a pure
// sine (a sampled sinusoid is an exact AR(2) process with its poles on the
// unit circle, so rho(A_z) = 1 and Algorithm 3.4's exact shift is
// alpha = beta / rho; before S_min samples the identifier is not ready),
// the CSV file, and every error path.
#include "adastab/simulate/diagnostics_record.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "adastab/control/ar_lqr_infinite.hpp"
#include "adastab/simulate/linear_plant.hpp"
#include "adastab/simulate/loop.hpp"
#include "support/loop_options.hpp"

namespace {
using adastab::FallbackReason;
using adastab::simulate::DiagnosticsRecord;
using adastab::simulate::LinearPlant;
using adastab::simulate::LoopOptions;
using adastab::simulate::SampledDataLoop;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

// Update k applies the reason script(k): None, or a fallback.
FallbackReason script(long long k) {
  if (k % 5 == 1) return FallbackReason::SolverFailed;
  if (k % 7 == 3) return FallbackReason::NonFiniteControl;
  return FallbackReason::None;
}

class ScriptedController final : public adastab::AdaptiveController<double> {
 public:
  ScriptedController() : AdaptiveController(1, 1, 0, 0) {
    mutable_diagnostics().channel_orders = Eigen::VectorXi::Zero(2);  // as if it identified two channels
  }
  const char* name() const noexcept override { return "Scripted"; }

 protected:
  void compute_control(const Input& in, Eigen::Ref<Vector> u) override {
    auto& d = mutable_diagnostics();
    const FallbackReason r = script(k_);
    if (r != FallbackReason::None) set_fallback(r);
    d.ar_order = static_cast<int>(k_ % 4);  // orders 1 + (order - 1) per channel
    d.channel_orders << (d.ar_order > 0 ? 1 : 0), (d.ar_order > 0 ? d.ar_order - 1 : 0);
    d.disturbance_model_radius = 0.5 + 0.001 * double(k_);
    d.alpha = 1.0 - 0.0001 * double(k_);
    ++k_;
    u(0) = -0.5 * in.state(0);
  }
  void fallback_control(const Input& in, Eigen::Ref<Vector> u) override { u(0) = -0.5 * in.state(0); }

 private:
  long long k_ = 0;
};


TEST(DiagnosticsRecord, RowsAndSharesFollowTheControllersUpdates) {
  LinearPlant<double> plant(Mat::Constant(1, 1, -1.0), Mat::Constant(1, 1, 1.0));
  plant.set_state(Vec::Ones(1));
  ScriptedController c;
  SampledDataLoop<double> loop(plant, c, adastab::test::loop_options(0.1, 10.0));
  const auto res = loop.run();
  ASSERT_TRUE(res.completed()) << res.message;
  const auto& d = res.diagnostics;
  const Eigen::Index N = 100;  // updates at t_0 .. t_99; row 100 (t_N) has none
  ASSERT_EQ(res.record.size(), N + 1);
  ASSERT_EQ(d.size(), N + 1);
  ASSERT_EQ(d.channels(), 2);
  long long expected[adastab::fallback_reason_count] = {};
  for (Eigen::Index k = 0; k < N; ++k) {
    const int code = static_cast<int>(script(k));
    ++expected[code];
    EXPECT_EQ(d.fallback_reason()(k), code) << k;
    EXPECT_EQ(res.record.fallback()(k), code != 0 ? 1.0 : 0.0) << k;
    EXPECT_EQ(d.ar_order()(k), double(k % 4)) << k;
    // Channel orders sum to the total; zero while no model.
    EXPECT_EQ(d.channel_orders().row(k).sum(), d.ar_order()(k)) << k;
    EXPECT_DOUBLE_EQ(d.disturbance_model_radius()(k), 0.5 + 0.001 * double(k));
    EXPECT_DOUBLE_EQ(d.alpha()(k), 1.0 - 0.0001 * double(k));
  }
  // The last row repeats the last update.
  EXPECT_EQ(d.table().row(N), d.table().row(N - 1));
  const auto& s = d.fallback_shares();
  EXPECT_EQ(s.updates, N);
  long long sum = 0, any = 0;
  for (int r = 0; r < adastab::fallback_reason_count; ++r) {
    EXPECT_EQ(s.by_reason[std::size_t(r)], expected[r]) << adastab::to_key(FallbackReason(r));
    EXPECT_DOUBLE_EQ(s.share(FallbackReason(r)), double(expected[r]) / double(N));
    sum += s.by_reason[std::size_t(r)];
    if (r != 0) any += expected[r];
  }
  EXPECT_EQ(sum, N);
  EXPECT_EQ(s.fallback, any);
  EXPECT_DOUBLE_EQ(s.fallback_share(), double(any) / double(N));
  EXPECT_DOUBLE_EQ(s.fallback_share() + s.share(FallbackReason::None), 1.0);
  EXPECT_EQ(s.fallback, c.diagnostics().fallback_count);
}

TEST(DiagnosticsRecord, ArLqrUnderASineReportsTheUnitRadiusAndTheExactShift) {
  // A damped oscillator driven through Bz by z = sin(2 t), h = 0.05.
  Mat A(2, 2), B(2, 1), Bz(2, 1);
  A << 0, 1, -4, -0.4;
  B << 0, 1;
  Bz << 0, 1;
  const double h = 0.05, beta = 0.99;
  const int S_min = 20;
  adastab::control::ArLqrInfiniteOptions<double> opt;
  opt.identifier.resize(1);
  opt.identifier[0].n_max = 4;
  opt.identifier[0].min_samples = S_min;
  opt.identifier[0].capacity = 100;
  opt.beta = beta;
  opt.alpha_policy = adastab::control::AlphaPolicy::Exact;
  adastab::control::ArLqrInfinite<double> c(A, B, Bz, h, Mat::Identity(2, 2), Mat::Identity(1, 1), opt);
  LinearPlant<double> plant(A, B, Bz);
  SampledDataLoop<double> loop(plant, c, adastab::test::loop_options(h, 10.0));
  loop.set_disturbance([](double t, Eigen::Ref<Vec> z) { z(0) = std::sin(2 * t); });
  const auto res = loop.run();
  ASSERT_TRUE(res.completed()) << res.message;
  const auto& d = res.diagnostics;
  ASSERT_EQ(d.channels(), 1);
  const Eigen::Index N = d.size() - 1;
  const int not_ready = static_cast<int>(FallbackReason::IdentificationNotReady);
  // The identifier holds k + 1 samples after the update at t_k: no model
  // until k + 1 = S_min.
  for (Eigen::Index k = 0; k < S_min - 1; ++k) {
    EXPECT_EQ(d.fallback_reason()(k), not_ready) << k;
    EXPECT_EQ(d.ar_order()(k), 0.0) << k;
    EXPECT_EQ(d.alpha()(k), 1.0) << k;
  }
  for (Eigen::Index k = S_min - 1; k < N; ++k) {
    ASSERT_GT(d.ar_order()(k), 0.0) << k;
    EXPECT_EQ(d.channel_orders()(k, 0), d.ar_order()(k)) << k;
    EXPECT_NEAR(d.disturbance_model_radius()(k), 1.0, 1e-6) << k;
    EXPECT_NEAR(d.alpha()(k), beta / d.disturbance_model_radius()(k), 1e-12) << k;
    EXPECT_EQ(d.fallback_reason()(k), 0.0) << k;
  }
  const auto& s = d.fallback_shares();
  EXPECT_EQ(s.updates, N);
  EXPECT_EQ(s.by_reason[std::size_t(not_ready)], S_min - 1);
  EXPECT_DOUBLE_EQ(s.fallback_share(), double(S_min - 1) / double(N));
}

TEST(DiagnosticsRecord, CsvHasTheNamedColumnsAndEveryStrideRow) {
  DiagnosticsRecord<double> r;
  r.configure(1, 5);
  adastab::ControllerDiagnostics<double> d;
  d.channel_orders = Eigen::VectorXi::Zero(1);
  for (int k = 0; k < 5; ++k) {
    d.ar_order = k;
    d.channel_orders(0) = k;
    d.fallback_reason = k == 0 ? FallbackReason::IdentificationNotReady : FallbackReason::None;
    r.append(d);
  }
  const auto path = (std::filesystem::temp_directory_path() / "adastab_test_diagnostics_record.csv").string();
  Vec t(5);
  t << 0.0, 0.125, 0.25, 0.375, 0.5;  // exact in binary: the file's digits are known
  r.write_csv(path, t, 2);
  std::ifstream f(path);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(f, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 4u);  // header, rows 0, 2, 4
  EXPECT_EQ(lines[0], "t,ar_order,ar_order_1,rho_z,rho_cl,alpha,fallback_reason");
  EXPECT_EQ(lines[1], "0,0,0,0,0,1,1");
  EXPECT_EQ(lines[2], "0.25,2,2,0,0,1,0");
  EXPECT_EQ(lines[3], "0.5,4,4,0,0,1,0");
  std::filesystem::remove(path);
}

TEST(DiagnosticsRecord, ErrorsNameTheViolatedCondition) {
  DiagnosticsRecord<double> r;
  EXPECT_THROW(r.configure(-1, 3), adastab::DimensionError);
  EXPECT_THROW(r.configure(1, -3), adastab::DimensionError);
  r.configure(1, 1);
  adastab::ControllerDiagnostics<double> d;
  EXPECT_THROW(r.set_last(d), adastab::DimensionError);  // empty
  EXPECT_THROW(r.append(d), adastab::DimensionError);    // 0 channel orders, 1 configured
  d.channel_orders = Eigen::VectorXi::Zero(1);
  r.append(d);
  EXPECT_THROW(r.append(d), adastab::DimensionError);  // capacity
  EXPECT_THROW(r.write_csv("unused.csv", Vec::Zero(1), 0), adastab::InvalidArgument);
  EXPECT_THROW(r.write_csv("unused.csv", Vec::Zero(2), 1), adastab::DimensionError);
  EXPECT_THROW(r.write_csv("/proc/adastab/none/d.csv", Vec::Zero(1), 1), adastab::IoError);
  EXPECT_STREQ(adastab::to_key(FallbackReason::DestabilisingGain), "destabilising_gain");
  EXPECT_STREQ(adastab::to_key(FallbackReason::None), "none");
}

}  // namespace
