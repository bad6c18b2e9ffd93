// The controller registry: every name constructs the controller it names from
// one ControlProblem, unknown names and missing fields give errors that name
// what is wrong, option blocks given by name reach their design, and a
// user-registered law is driven like a built-in one.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "adastab/registry/registry.hpp"
// Only for the option blocks set below (the registry header needs none of them).
#include "adastab/baseline/hinf.hpp"
#include "adastab/baseline/lqg.hpp"
#include "adastab/baseline/lqr.hpp"
#include "adastab/registry/factories.hpp"

namespace {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

// Two-mass chain, force on mass 1, disturbance force on mass 2.
adastab::ControlProblem<double> chain_problem() {
  adastab::ControlProblem<double> p;
  const double k = 4, c = 0.1;
  p.A = Mat::Zero(4, 4);
  p.A.topRightCorner(2, 2).setIdentity();
  p.A(2, 0) = -2 * k; p.A(2, 1) = k; p.A(3, 0) = k; p.A(3, 1) = -k;
  p.A(2, 2) = -2 * c; p.A(2, 3) = c; p.A(3, 2) = c; p.A(3, 3) = -c;
  p.B = Mat::Zero(4, 1); p.B(2, 0) = 1;
  p.Bz = Mat::Zero(4, 1); p.Bz(3, 0) = 1;
  p.Q = Mat::Identity(4, 4);
  p.R = Mat::Identity(1, 1);
  p.h = 0.05;
  p.horizon = 40;
  p.K0 = Mat::Zero(1, 4);  // the chain is damped: zero gain is stabilising
  return p;
}

/// The chain's two mass positions as the measurements (the output-feedback designs).
Mat position_sensors() {
  Mat C = Mat::Zero(2, 4);
  C(0, 0) = 1;
  C(1, 1) = 1;
  return C;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(Registry, DefaultRegistryHoldsEveryBuiltInName) {
  const std::vector<std::string> expected{"ar_lqr_finite",   "ar_lqr_infinite", "clipped_lqr",      "hinf",
                                          "lqg",             "lqr",             "lyapunov_switching", "open_loop_optimal",
                                          "optimal_passive", "passive",         "policy_iteration", "skyhook"};
  const auto r = adastab::default_registry<double>();
  EXPECT_EQ(r.names(), expected);
  for (const auto& name : expected) EXPECT_FALSE(r.description(name).empty()) << name;
  EXPECT_THROW(r.description("lqrr"), adastab::InvalidArgument);
}

TEST(Registry, UnknownNameListsTheKnownOnes) {
  const auto r = adastab::default_registry<double>();
  const auto msg = message_of([&] { r.create("lqrr", chain_problem()); });
  EXPECT_NE(msg.find("lqrr"), std::string::npos) << msg;
  EXPECT_NE(msg.find("ar_lqr_finite"), std::string::npos) << msg;
  EXPECT_THROW(r.create("lqrr", chain_problem()), adastab::InvalidArgument);
}

TEST(Registry, AdaptiveActiveControllersConstructByName) {
  const auto r = adastab::default_registry<double>();
  for (const char* name : {"ar_lqr_finite", "ar_lqr_infinite", "policy_iteration"}) {
    auto c = r.create(name, chain_problem());
    ASSERT_TRUE(c) << name;
    EXPECT_EQ(c->state_size(), 4) << name;
    EXPECT_EQ(c->input_size(), 1) << name;
    const Vec x = Vec::Ones(4), z = Vec::Zero(c->disturbance_size());
    const Vec u = c->update({0.0, x, z});
    EXPECT_TRUE(u.allFinite()) << name;
  }
}

TEST(Registry, MissingFieldIsNamed) {
  const auto r = adastab::default_registry<double>();
  auto p = chain_problem();
  p.Bz.resize(0, 0);
  const auto msg = message_of([&] { r.create("ar_lqr_infinite", p); });
  EXPECT_NE(msg.find("problem.Bz"), std::string::npos) << msg;
  p = chain_problem();
  p.h = 0;
  EXPECT_NE(message_of([&] { r.create("ar_lqr_finite", p); }).find("problem.h"), std::string::npos);
  p = chain_problem();
  p.K0.resize(0, 0);
  EXPECT_NE(message_of([&] { r.create("policy_iteration", p); }).find("problem.K0"), std::string::npos);
  EXPECT_NE(message_of([&] { r.create("lyapunov_switching", chain_problem()); }).find("problem.bilinear"),
            std::string::npos);
}

// One oscillator with a semi-active damper: x' = [v; -k q - u v] (+ force z).
adastab::ControlProblem<double> damper_problem() {
  adastab::ControlProblem<double> p;
  p.A = Mat::Zero(2, 2);
  p.A(0, 1) = 1;
  p.A(1, 0) = -4;
  Mat B1 = Mat::Zero(2, 2);
  B1(1, 1) = -1;
  p.bilinear = {B1};
  p.Bz = Mat::Zero(2, 1);
  p.Bz(1, 0) = 1;
  p.u_min = Vec::Constant(1, 0.1);
  p.u_max = Vec::Constant(1, 2.0);
  p.u0 = Vec::Constant(1, 1.0);
  p.Q = Mat::Identity(2, 2);
  p.R = Mat::Identity(1, 1);
  p.h = 0.05;
  p.x0 = Vec::Ones(2);
  p.disturbance_trajectory = Mat::Zero(1, 6);
  p.S_abs = Mat(1, 2);
  p.S_abs << 0, 1;
  p.S_rel = p.S_abs;
  return p;
}

TEST(Registry, SemiActiveControllersConstructByNameAndStayInTheBox) {
  const auto r = adastab::default_registry<double>();
  for (const char* name :
       {"passive", "optimal_passive", "clipped_lqr", "skyhook", "lyapunov_switching", "open_loop_optimal"}) {
    auto c = r.create(name, damper_problem());
    ASSERT_TRUE(c) << name;
    EXPECT_EQ(c->state_size(), 2) << name;
    EXPECT_EQ(c->input_size(), 1) << name;
    const Vec x = Vec::Ones(2);
    const Vec u = c->update({0.0, x});
    EXPECT_GE(u(0), 0.1 - 1e-12) << name;
    EXPECT_LE(u(0), 2.0 + 1e-12) << name;
  }
  // Passive without u0: maximal damping.
  auto p = damper_problem();
  p.u0.resize(0);
  EXPECT_DOUBLE_EQ(r.create("passive", p)->update({0.0, Vec::Ones(2)})(0), 2.0);
  // The optimum of a constant damper is no worse than the bounds (closed forms in test_optimal_passive).
  p = damper_problem();
  p.S_rel.resize(0, 0);
  EXPECT_NE(message_of([&] { r.create("skyhook", p); }).find("problem.S_rel"), std::string::npos);
  p = damper_problem();
  p.x0.resize(0);
  EXPECT_NE(message_of([&] { r.create("open_loop_optimal", p); }).find("problem.x0"), std::string::npos);
}

TEST(Registry, LqrByNameMatchesItsDare) {
  const auto r = adastab::default_registry<double>();
  auto c = r.create("lqr", chain_problem());
  EXPECT_EQ(c->disturbance_size(), 1);  // accepts the scenario's disturbance input
  const Vec x = Vec::Ones(4), z = Vec::Zero(1);
  const Vec u = c->update({0.0, x, z});
  const Vec expected = -c->diagnostics().state_gain * x;
  EXPECT_NEAR(u(0), expected(0), 1e-14);
  EXPECT_LT(c->diagnostics().closed_loop_radius, 1.0);
}

TEST(Registry, LqgIsOutputFeedback) {
  const auto r = adastab::default_registry<double>();
  auto p = chain_problem();
  p.C = position_sensors();
  p.W = 1e-2 * Mat::Identity(4, 4);
  p.V = 1e-4 * Mat::Identity(2, 2);
  auto c = r.create("lqg", p);
  EXPECT_EQ(c->state_size(), 0);
  EXPECT_EQ(c->measurement_size(), 2);
  const Vec y = Vec::Ones(2), z = Vec::Zero(1);
  EXPECT_TRUE(c->update(adastab::ControllerInput<double>::output_feedback(0.0, y, z)).allFinite());
  p.measurement_delay = true;
  EXPECT_TRUE(r.create("lqg", p)->update(adastab::ControllerInput<double>::output_feedback(0.0, y, z)).allFinite());
  p.V.resize(0, 0);
  EXPECT_NE(message_of([&] { r.create("lqg", p); }).find("problem.V"), std::string::npos);
}

TEST(Registry, HinfIsOutputFeedbackWithTheMeasuredDisturbance) {
  const auto r = adastab::default_registry<double>();
  auto p = chain_problem();
  p.C = position_sensors();
  p.V = 1e-4 * Mat::Identity(2, 2);
  auto c = r.create("hinf", p);
  EXPECT_EQ(c->state_size(), 0);
  EXPECT_EQ(c->measurement_size(), 2);
  EXPECT_EQ(c->disturbance_size(), 1);
  const Vec y = Vec::Ones(2), z = Vec::Zero(1);
  EXPECT_TRUE(c->update(adastab::ControllerInput<double>::output_feedback(0.0, y, z)).allFinite());
  p.N = Mat::Zero(4, 1);
  EXPECT_NE(message_of([&] { r.create("hinf", p); }).find("problem.N"), std::string::npos);
}

// Without V and Dz the registry's "hinf" is the thesis' Sec. 5.2 plant as
// baseline::measured_disturbance_plant() builds it, to the last bit: the
// building study designs its H-infinity comparator through the registry and
// its published figures were computed with that construction.
TEST(Registry, HinfWithoutNoiseDataIsTheMeasuredDisturbancePlant) {
  const auto r = adastab::default_registry<double>();
  auto p = chain_problem();
  p.C = position_sensors();
  auto c = r.create("hinf", p);
  const auto g = adastab::baseline::measured_disturbance_plant<double>(p.A, p.B, p.Bz, p.C, p.Q, p.R);
  const adastab::baseline::HinfController<double> direct(adastab::baseline::hinf_synthesis(g), p.h, 1);
  const auto& via = dynamic_cast<const adastab::baseline::HinfController<double>&>(*c);
  EXPECT_EQ((via.discrete_A() - direct.discrete_A()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((via.discrete_B() - direct.discrete_B()).cwiseAbs().maxCoeff(), 0.0);
}

TEST(Registry, LimitsBecomeSaturation) {
  const auto r = adastab::default_registry<double>();
  auto p = chain_problem();
  p.u_min = Vec::Constant(1, -0.01);
  p.u_max = Vec::Constant(1, 0.01);
  auto c = r.create("ar_lqr_infinite", p);
  const Vec x = Vec::Constant(4, 10.0), z = Vec::Zero(1);
  const Vec u = c->update({0.0, x, z});
  EXPECT_LE(std::abs(u(0)), 0.01 + 1e-15);
  EXPECT_TRUE(c->diagnostics().saturated);
}

TEST(Registry, OptionBlockByNameReachesItsDesign) {
  const auto r = adastab::default_registry<double>();
  auto p = chain_problem();
  adastab::baseline::LqrOptions<double> lqr;
  lqr.parameter_size = 3;  // not set from the problem: the block's value is used
  p.options["lqr"] = lqr;
  EXPECT_EQ(r.create("lqr", p)->parameter_size(), 3);
  EXPECT_EQ(r.create("lqr", chain_problem())->parameter_size(), 0);
  // Another name's block is not read.
  EXPECT_EQ(r.create("ar_lqr_infinite", p)->parameter_size(), 0);

  p.C = Mat::Identity(4, 4);
  p.W = 1e-2 * Mat::Identity(4, 4);
  p.V = 1e-4 * Mat::Identity(4, 4);
  adastab::baseline::LqgOptions<double> lqg;
  lqg.measurement_source = adastab::baseline::LqgMeasurementSource::State;
  p.options["lqg"] = lqg;
  auto c = r.create("lqg", p);
  EXPECT_EQ(c->state_size(), 4);
  EXPECT_EQ(c->measurement_size(), 0);
  EXPECT_TRUE(c->update({0.0, Vec::Ones(4), Vec::Zero(1)}).allFinite());
  // The factory function is the registered design.
  EXPECT_EQ(adastab::registry::make_lqg(p)->state_size(), 4);
}

TEST(Registry, OptionBlockOfAnotherTypeIsNamed) {
  const auto r = adastab::default_registry<double>();
  auto p = chain_problem();
  p.options["lqr"] = adastab::baseline::LqgOptions<double>{};
  const auto msg = message_of([&] { r.create("lqr", p); });
  EXPECT_NE(msg.find("problem.options[\"lqr\"]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("baseline::LqrOptions<double>"), std::string::npos) << msg;
  EXPECT_THROW(r.create("lqr", p), adastab::InvalidArgument);
  p.options["lqr"] = std::any{};  // an empty entry means the defaults
  EXPECT_NO_THROW(r.create("lqr", p));
}

// A user's own law, registered beside the built-ins.
class Zero final : public adastab::AdaptiveController<double> {
 public:
  explicit Zero(Eigen::Index n, Eigen::Index m) : AdaptiveController(n, m, 0, 0) {}
  const char* name() const noexcept override { return "Zero"; }

 protected:
  void compute_control(const Input&, Eigen::Ref<Vector> u) override { u.setZero(); }
  void fallback_control(const Input&, Eigen::Ref<Vector> u) override { u.setZero(); }
};

TEST(Registry, UserLawRegistersAndReplaces) {
  auto r = adastab::default_registry<double>();
  r.add("zero", [](const adastab::ControlProblem<double>& p) {
    return std::make_unique<Zero>(p.states(), p.inputs());
  });
  EXPECT_TRUE(r.contains("zero"));
  auto c = r.create("zero", chain_problem());
  EXPECT_STREQ(c->name(), "Zero");
  EXPECT_THROW(r.add("", nullptr), adastab::InvalidArgument);
  EXPECT_THROW(r.add("x", nullptr), adastab::InvalidArgument);
}

// A user's law with its own option block, read through ControlProblem::options_for.
struct GainOptions {
  double gain = 0;
};

class ConstantGain final : public adastab::AdaptiveController<double> {
 public:
  ConstantGain(Eigen::Index n, Eigen::Index m, double g) : AdaptiveController(n, m, 0, 0), g_(g) {}
  const char* name() const noexcept override { return "ConstantGain"; }

 protected:
  void compute_control(const Input& in, Eigen::Ref<Vector> u) override { u.setConstant(-g_ * in.state(0)); }
  void fallback_control(const Input&, Eigen::Ref<Vector> u) override { u.setZero(); }

 private:
  double g_;
};

TEST(Registry, UserLawReadsItsOwnOptionBlock) {
  auto r = adastab::default_registry<double>();
  r.add("gain", [](const adastab::ControlProblem<double>& p) {
    return std::make_unique<ConstantGain>(p.states(), p.inputs(), p.options_for<GainOptions>("gain").gain);
  });
  auto p = chain_problem();
  EXPECT_EQ(r.create("gain", p)->update({0.0, Vec::Ones(4)})(0), 0.0);
  p.options["gain"] = GainOptions{2.5};
  EXPECT_EQ(r.create("gain", p)->update({0.0, Vec::Ones(4)})(0), -2.5);
  p.options["gain"] = 2.5;  // a double, not a GainOptions
  EXPECT_NE(message_of([&] { r.create("gain", p); }).find("problem.options[\"gain\"]"), std::string::npos);
}

}  // namespace
