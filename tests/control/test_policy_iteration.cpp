// Policy iteration (thesis Chapter 4, Algorithm 4.1): convergence to the CARE
// gain of the true plant (Theorem 4.1), also after a sudden stiffness loss
// (Sec. 5.4), Lemma 4.2 monotonicity, exact identification of the Lyapunov
// value function (Eq. (4.13)), the excitation guard, never-NaN, preconditions
// and no allocation in update().
//
// Independent oracles (nothing from the library under test):
//  * Lyapunov: Kronecker-product linear solve (n^2 x n^2, full-pivot LU);
//  * CARE: stable invariant subspace of the Hamiltonian (complex eigenvectors);
//  * plant: exact closed-loop propagation x' = (A - B K) x between
//    measurement instants by the matrix exponential, and the exact cost
//    integral int x'(Q + K'RK)x dt by Van Loan's block exponential.
// The controller itself is never given A.
#include "support/allocation_counter.hpp"  // counts every allocation of the process

#include "adastab/control/policy_iteration.hpp"
#include "support/linalg_scalars.hpp"  // long double / float solvers compiled once

#include <gtest/gtest.h>

#include <complex>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <type_traits>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>


namespace {
using adastab::FallbackReason;
using adastab::IntervalOutcome;
using adastab::PolicyIteration;
using adastab::PolicyIterationOptions;
using adastab::PolicyRestart;
using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;
using PI = PolicyIteration<double>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------- oracles ---
// A' X + X A + W = 0 by vec(A'X + XA) = (I (x) A' + A' (x) I) vec(X).
Mat lyapunov_oracle(const Mat& A, const Mat& W) {
  const Eigen::Index n = A.rows();
  Mat L = Mat::Zero(n * n, n * n);
  const Mat I = Mat::Identity(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      L.block(i * n, j * n, n, n) += I(i, j) * A.transpose();
      L.block(i * n, j * n, n, n) += A(j, i) * I;
    }
  Vec w = Eigen::Map<const Vec>(W.data(), n * n);
  Vec x = L.fullPivLu().solve(-w);
  Mat X = Eigen::Map<Mat>(x.data(), n, n);
  return (X + X.transpose()) / 2;
}

// CARE A'P + PA - P B R^-1 B' P + Q = 0 from the stable eigenvectors of the
// Hamiltonian [[A, -B R^-1 B'], [-Q, -A']]; returns the gain K = R^-1 B' P.
Mat care_gain_oracle(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, Mat* Pout = nullptr) {
  const Eigen::Index n = A.rows();
  Mat H(2 * n, 2 * n);
  H << A, -B * R.llt().solve(B.transpose()), -Q, -A.transpose();
  Eigen::EigenSolver<Mat> es(H);
  Eigen::MatrixXcd V(2 * n, n);
  Eigen::Index c = 0;
  for (Eigen::Index k = 0; k < 2 * n; ++k)
    if (es.eigenvalues()(k).real() < 0) V.col(c++) = es.eigenvectors().col(k);
  EXPECT_EQ(c, n);
  Eigen::MatrixXcd Pc = V.bottomRows(n) * V.topRows(n).inverse();
  Mat P = Pc.real();
  P = (P + P.transpose()) / 2;
  if (Pout) *Pout = P;
  return R.llt().solve(B.transpose() * P);
}

double rel(const Mat& a, const Mat& b) { return (a - b).norm() / b.norm(); }

// ------------------------------------------------------------------ plants ---
// Sec. 5.4: two masses, springs k1, k2, k3 (Eqs. (5.95)-(5.99)), state
// [q1 q2 dq1 dq2], force on mass 2.
Mat oscillators_A(double k3, double m1 = 1, double m2 = 1, double k1 = 1, double k2 = 1) {
  Mat M = Mat::Zero(2, 2), K(2, 2);
  M.diagonal() << m1, m2;
  K << k1 + k2, -k2, -k2, k2 + k3;
  Mat A = Mat::Zero(4, 4);
  A.topRightCorner(2, 2).setIdentity();
  A.bottomLeftCorner(2, 2) = -M.inverse() * K;
  return A;
}
Mat oscillators_B() {
  Mat B = Mat::Zero(4, 1);
  B(3, 0) = 1.0;
  return B;
}
// The thesis' damping law (5.104), u = [0 0 0 -4] x, in our u = -K x.
Mat thesis_K0() {
  Mat Kt(1, 4);
  Kt << 0, 0, 0, -4;
  return PI::from_thesis_gain(Kt);
}
Vec oscillators_x0() {
  Vec x = Vec::Zero(4);
  x(0) = 5e-2;
  return x;
}

// Exact closed-loop plant: x' = (A - B K) x with the controller's gain; the
// running cost over each step by Van Loan: expm([[-Acl', W], [0, Acl]] dt) =
// [[*, F12], [0, Phi]], int_0^dt e^{Acl' t} W e^{Acl t} dt = Phi' F12.
struct ExactPlant {
  Mat A, B, Q, R;
  double t = 0;
  Vec x;
  // optional jump: at t = Ts the plant becomes A2 and the state is reset to xr
  bool has_jump = false;
  double Ts = 0;
  Mat A2;
  Vec xr;

  // Propagate over [t, t + dt] under u = -K x; returns the exact cost.
  double step(const Mat& K, double dt) {
    double cost = 0;
    if (has_jump && t < Ts && t + dt > Ts) {
      cost += flow(K, Ts - t);
      A = A2;
      x = xr;
      has_jump = false;
      cost += flow(K, t + dt - Ts);
    } else {
      cost += flow(K, dt);
    }
    t += dt;
    return cost;
  }
  double flow(const Mat& K, double dt) {
    const Eigen::Index n = A.rows();
    const Mat Acl = A - B * K;
    const Mat W = Q + K.transpose() * R * K;
    Mat M = Mat::Zero(2 * n, 2 * n);
    M.topLeftCorner(n, n) = -Acl.transpose();
    M.topRightCorner(n, n) = W;
    M.bottomRightCorner(n, n) = Acl;
    const Mat E = (M * dt).exp();
    const Mat Phi = E.bottomRightCorner(n, n);
    Mat Wd = Phi.transpose() * E.topRightCorner(n, n);
    Wd = (Wd + Wd.transpose()) / 2;
    const double c = x.dot(Wd * x);
    x = Phi * x;
    return c;
  }
};

// Drives the controller at the measurement instants (one update per
// measurement): update(t, x(t), cost over the previous step), then the plant
// flows under the (possibly new) gain. `measured` = false feeds NaN costs.
struct Loop {
  Loop(PI& controller, ExactPlant& p, double spacing) : c(controller), plant(p), dt(spacing) {}
  PI& c;
  ExactPlant& plant;
  double dt;
  bool measured = true;
  int substeps = 1;  // caller steps per measurement spacing
  double cost = kNaN;
  long long* allocations = nullptr;  // if set: heap allocations inside update()
  std::vector<Mat> improved_P;  // value functions at "improved" outcomes
  std::vector<Mat> improved_K;  // the policy each of them belongs to

  void run_until(double T) {
    const double h = dt / substeps;
    while (plant.t < T - 1e-9) {
      const long long before = c.status().intervals;
      const Mat Kbefore = c.gain();
      const PI::Input in(plant.t, plant.x, PI::Input::empty(), PI::Input::empty(), measured ? cost : kNaN);
      {
        adastab::test::AllocationScope scope;
        c.update(in);
        if (allocations) *allocations += scope.allocations();
      }
      EXPECT_TRUE(c.control().allFinite());
      if (c.status().intervals != before && std::getenv("PI_TRACE"))
        std::printf("t=%7.3f %-24s cond %.3g change %.3g |x| %.3g\n", plant.t,
                    adastab::to_string(c.status().last_outcome), c.status().last_condition,
                    c.status().last_relative_change, plant.x.norm());
      if (c.status().intervals != before && c.status().last_outcome == IntervalOutcome::Improved) {
        improved_P.push_back(c.status().value_matrix);
        improved_K.push_back(Kbefore);
      }
      cost = plant.step(c.gain(), h);
    }
  }
};

ExactPlant oscillators_plant(double k3 = 30.0) {
  ExactPlant p;
  p.A = oscillators_A(k3);
  p.B = oscillators_B();
  p.Q = Mat::Identity(4, 4);
  p.R = Mat::Identity(1, 1);
  p.x = oscillators_x0();
  return p;
}

// ------------------------------------------------------------------- tests ---

// The usage example of docs/controllers_policy_iteration.md (keep in sync).
TEST(PolicyIteration, DocumentationExample) {
  // --- begin example ---
  // Plant x' = A x + B u with A unknown to the controller (Sec. 5.4).
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(4, 1);
  B(3, 0) = 1.0;
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(4, 4);
  const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(1, 1);
  Eigen::MatrixXd K0_thesis(1, 4);  // thesis convention u = K x, Eq. (5.104)
  K0_thesis << 0, 0, 0, -4;
  adastab::PolicyIterationOptions<double> opt;  // dt = 0.165 s, N = n(n+1)/2 = 10
  adastab::PolicyIteration<double> pi(B, Q, R,
                                      adastab::PolicyIteration<double>::from_thesis_gain(K0_thesis), opt);
  Eigen::VectorXd x(4);
  x << 0.05, 0, 0, 0;
  double cost = std::numeric_limits<double>::quiet_NaN();  // unknown before the first step
  for (int k = 0; k < 3; ++k) {
    const double t = k * opt.measurement_spacing;
    adastab::ControllerInput<double> in(t, x);  // no disturbance channels
    in.running_cost = cost;                      // int_{t-dt}^{t} (x'Qx + u'Ru), or NaN
    const Eigen::VectorXd& u = pi.update(in);    // u = -K x
    // ... apply u until t + 0.165 s, measure x and int (x'Qx + u'Ru) dt ...
    (void)u;
    cost = std::numeric_limits<double>::quiet_NaN();  // NaN: the controller integrates itself
  }
  const Eigen::MatrixXd& K = pi.diagnostics().state_gain;  // u = -K x
  // --- end example ---
  EXPECT_EQ(K.rows(), 1);
  EXPECT_STREQ(pi.diagnostics().phase, "learning");
  EXPECT_EQ(pi.measurements(), 10);
  EXPECT_TRUE(pi.gain().isApprox(thesis_K0().eval() * 1.0));
}

TEST(PolicyIteration, FromThesisGainFlipsTheSign) {
  EXPECT_DOUBLE_EQ(thesis_K0()(0, 3), 4.0);
  EXPECT_DOUBLE_EQ(thesis_K0()(0, 0), 0.0);
}

// Eq. (4.13): for a fixed policy the identified P is the closed-loop Lyapunov
// solution (noise-free, exact cost integrals). Controller constructed without A.
TEST(PolicyIteration, IdentifiesLyapunovValueFunctionOfFixedPolicy) {
  ExactPlant plant = oscillators_plant();
  PI c(plant.B, plant.Q, plant.R, thesis_K0());  // no A anywhere
  Loop loop{c, plant, 0.165};
  loop.run_until(10 * 0.165 + 1e-6);  // one interval: 11 measurements
  ASSERT_EQ(c.status().intervals, 1);
  ASSERT_EQ(c.status().last_outcome, IntervalOutcome::Improved);
  const Mat K0 = thesis_K0();
  const Mat Acl = oscillators_A(30.0) - plant.B * K0;
  const Mat P = lyapunov_oracle(Acl, plant.Q + K0.transpose() * plant.R * K0);
  const double e = rel(c.status().value_matrix, P);
  std::printf("first interval: cond %.3g, ||P - P_lyap||/||P_lyap|| = %.3g\n", c.status().last_condition, e);
  EXPECT_LT(e, 1e-8);
  // The new gain is Eq. (4.17) in our sign.
  EXPECT_LT(rel(c.gain(), plant.R.llt().solve(plant.B.transpose() * P)), 1e-8);
}

// Theorem 4.1 on the Sec. 5.4 scenario, including the stiffness drop at Ts =
// 30 s with the state reset to x0 (docs/interpretations.md#state-reset-at-damage).
TEST(PolicyIteration, ConvergesToCareGainBeforeAndAfterStiffnessLoss) {
  ExactPlant plant = oscillators_plant(30.0);
  plant.has_jump = true;
  plant.Ts = 30.0;
  plant.A2 = oscillators_A(0.3);
  plant.xr = oscillators_x0();
  PolicyIterationOptions<double> o;  // the thesis' timing: dt = 0.165 s, N = 10
  if (std::getenv("PI_N")) o.measurements = std::atoi(std::getenv("PI_N"));
  if (std::getenv("PI_COND")) o.max_condition = std::atof(std::getenv("PI_COND"));
  if (std::getenv("PI_HELD")) o.restart = PolicyRestart::HeldPolicy;
  PI c(plant.B, plant.Q, plant.R, thesis_K0(), o);
  Loop loop{c, plant, o.measurement_spacing};
  const Mat K1 = care_gain_oracle(oscillators_A(30.0), plant.B, plant.Q, plant.R);
  const Mat K2 = care_gain_oracle(oscillators_A(0.3), plant.B, plant.Q, plant.R);
  loop.run_until(29.9);
  const auto& s = c.status();
  const double e1 = rel(c.gain(), K1);
  std::printf("before Ts: %s, intervals %lld, updates %lld, rejected %lld, ||K-K*||/||K*|| = %.3g\n",
              s.learning ? "learning" : "holding", s.intervals, s.policy_updates, s.rejected_intervals, e1);
  EXPECT_FALSE(s.learning);
  EXPECT_LT(e1, 1e-4);
  EXPECT_EQ(s.change_detections, 0);
  const long long updates_before = s.policy_updates;
  loop.run_until(60.0);
  const double e2 = rel(c.gain(), K2);
  std::printf("after Ts: %s, intervals %lld, updates %lld, detections %lld, rejected %lld, ||K-K*||/||K*|| = %.3g\n",
              s.learning ? "learning" : "holding", s.intervals, s.policy_updates - updates_before,
              s.change_detections, s.rejected_intervals, e2);
  EXPECT_GE(s.change_detections, 1);
  EXPECT_FALSE(s.learning);
  EXPECT_LT(e2, 1e-4);
}

// Lemma 4.2: V^{mu_{i+1}} <= V^{mu_i}, i.e. P_i - P_{i+1} >= 0 along the
// iteration, and each identified P_i is the Lyapunov solution of its policy.
TEST(PolicyIteration, ValueFunctionsDecreaseMonotonically) {
  ExactPlant plant = oscillators_plant(30.0);
  PI c(plant.B, plant.Q, plant.R, thesis_K0());
  Loop loop{c, plant, 0.165};
  loop.run_until(29.0);
  ASSERT_GE(loop.improved_P.size(), 3u);
  const Mat A = oscillators_A(30.0);
  for (std::size_t i = 0; i < loop.improved_P.size(); ++i) {
    const Mat& K = loop.improved_K[i];
    const Mat P = lyapunov_oracle(A - plant.B * K, plant.Q + K.transpose() * plant.R * K);
    EXPECT_LT(rel(loop.improved_P[i], P), 1e-6) << "iteration " << i;
    if (i + 1 < loop.improved_P.size()) {
      const Mat D = loop.improved_P[i] - loop.improved_P[i + 1];
      Eigen::SelfAdjointEigenSolver<Mat> es(D);
      EXPECT_GE(es.eigenvalues().minCoeff(), -1e-8 * loop.improved_P[i].norm()) << "iteration " << i;
    }
  }
}


// Scenario with a change detection and a (re)convergence, parametrised by options.
struct Scenario {
  double e_before, e_after;
  long long detections;
  bool learning_at_end;
};
Scenario run_stiffness_loss(const PolicyIterationOptions<double>& o, int substeps = 1, bool measured = true) {
  ExactPlant plant = oscillators_plant(30.0);
  plant.has_jump = true;
  plant.Ts = 30.0;
  plant.A2 = oscillators_A(0.3);
  plant.xr = oscillators_x0();
  PI c(plant.B, plant.Q, plant.R, thesis_K0(), o);
  Loop loop{c, plant, o.measurement_spacing};
  loop.substeps = substeps;
  loop.measured = measured;
  const Mat K1 = care_gain_oracle(oscillators_A(30.0), plant.B, plant.Q, plant.R);
  const Mat K2 = care_gain_oracle(oscillators_A(0.3), plant.B, plant.Q, plant.R);
  loop.run_until(29.9);
  Scenario r;
  r.e_before = rel(c.gain(), K1);
  loop.run_until(60.0);
  r.e_after = rel(c.gain(), K2);
  r.detections = c.status().change_detections;
  r.learning_at_end = c.status().learning;
  std::printf("  before %.3g after %.3g detections %lld learning %d intervals %lld\n", r.e_before, r.e_after,
              r.detections, int(r.learning_at_end), c.status().intervals);
  return r;
}

TEST(PolicyIteration, RestartFromHeldPolicyAlsoConverges) {
  PolicyIterationOptions<double> o;
  o.restart = PolicyRestart::HeldPolicy;
  const Scenario r = run_stiffness_loss(o);
  EXPECT_LT(r.e_before, 1e-4);
  EXPECT_LT(r.e_after, 1e-4);
  EXPECT_GE(r.detections, 1);
}

// Eq. (5.103): N > n(n+1)/2 rows, least squares (exact data: zero residual).
TEST(PolicyIteration, LeastSquaresWithMoreMeasurements) {
  PolicyIterationOptions<double> o;
  o.measurements = 20;
  const Scenario r = run_stiffness_loss(o);
  EXPECT_LT(r.e_before, 1e-4);
  EXPECT_LT(r.e_after, 1e-4);
  EXPECT_GE(r.detections, 1);
}

// Thesis-literal holding (no final improvement step): the held gain is K_i.
TEST(PolicyIteration, ThesisLiteralHoldIsLessAccurate) {
  PolicyIterationOptions<double> o;
  o.final_improvement = false;
  const Scenario r = run_stiffness_loss(o);
  EXPECT_LT(r.e_before, 1e-2);
  EXPECT_LT(r.e_after, 1e-2);
}

// Running cost not measured: trapezoidal rule on the controller's own samples
// (caller at 5 ms, measurements every 0.165 s). O(delta^2) bias.
TEST(PolicyIteration, TrapezoidalCostWhenNotMeasured) {
  PolicyIterationOptions<double> o;
  const Scenario r = run_stiffness_loss(o, /*substeps=*/33, /*measured=*/false);
  EXPECT_LT(r.e_before, 1e-3);
  EXPECT_LT(r.e_after, 1e-3);
  EXPECT_GE(r.detections, 1);
}

// Random damped mechanical systems, n = 4 (2 DOF), m = 1 and 2.
TEST(PolicyIteration, RandomMechanicalSystemsConvergeToCare) {
  std::mt19937 gen(12345);
  std::uniform_real_distribution<double> U(0.5, 2.0);
  for (int trial = 0; trial < 10; ++trial) {
    const int m = 1 + trial % 2;
    Mat L = Mat::Random(2, 2);
    Mat Ks = L * L.transpose() + U(gen) * Mat::Identity(2, 2);
    Mat Cs = 0.1 * Ks + 0.05 * Mat::Identity(2, 2);
    Mat Ms = Mat::Identity(2, 2);
    Ms.diagonal() << U(gen), U(gen);
    Mat A = Mat::Zero(4, 4);
    A.topRightCorner(2, 2).setIdentity();
    A.bottomLeftCorner(2, 2) = -Ms.inverse() * Ks;
    A.bottomRightCorner(2, 2) = -Ms.inverse() * Cs;
    const Mat F = Mat::Random(2, m);
    Mat B = Mat::Zero(4, m);
    B.bottomRows(2) = Ms.inverse() * F;
    // K0: collocated velocity feedback u = -F' dq/dt, "control that mimics
    // internal damping" (Sec. 4.2); stabilising for any Ms, Ks, Cs > 0.
    Mat K0 = Mat::Zero(m, 4);
    K0.rightCols(2) = F.transpose();
    ExactPlant plant;
    plant.A = A;
    plant.B = B;
    plant.Q = Mat::Identity(4, 4);
    plant.R = Mat::Identity(m, m);
    plant.x = Vec::Random(4);
    // These plants are slower than Sec. 5.4's (periods of 3-9 s): an interval
    // of 10 x 0.165 s sees too little of the motion (cond ~ 1e12, rejected by
    // the guard), so the timing is scaled to the plant: N = 20 rows (least
    // squares, Eq. (5.103)) 0.5 s apart. (N = 10 at 0.5 s reaches 2e-4 on
    // one trial: the last accepted interval had cond ~ 1e11.)
    PolicyIterationOptions<double> o;
    o.measurement_spacing = 0.5;
    o.measurements = 20;
    PI c(B, plant.Q, plant.R, K0, o);
    Loop loop{c, plant, o.measurement_spacing};
    loop.run_until(120.0);
    const double e = rel(c.gain(), care_gain_oracle(A, B, plant.Q, plant.R));
    std::printf("  trial %d (m = %d): %s, intervals %lld, ||K-K*||/||K*|| = %.3g\n", trial, m,
                c.status().learning ? "learning" : "holding", c.status().intervals, e);
    EXPECT_FALSE(c.status().learning) << "trial " << trial;
    EXPECT_LT(e, 1e-4) << "trial " << trial;
  }
}

// Excitation guard: once converged, a long holding phase on an unchanged plant
// whose state settles onto its slowest mode raises no false detection; the
// settled intervals are rejected (ExcitationTooLow) and the gain stays.
TEST(PolicyIteration, GuardPreventsFalseDetectionWhileSettled) {
  ExactPlant plant = oscillators_plant(30.0);
  PI c(plant.B, plant.Q, plant.R, thesis_K0());
  Loop loop{c, plant, 0.165};
  loop.run_until(20.0);
  ASSERT_FALSE(c.status().learning);
  const Mat K = c.gain();
  bool saw_guard = false;
  while (plant.t < 400.0) {
    const long long before = c.status().intervals;
    loop.run_until(plant.t + 0.165);
    if (c.status().intervals != before && c.status().last_outcome == IntervalOutcome::IllConditioned) {
      saw_guard = true;
      EXPECT_TRUE(c.diagnostics().fallback_active);
      EXPECT_EQ(c.diagnostics().fallback_reason, FallbackReason::ExcitationTooLow);
    }
  }
  std::printf("  |x(400)| = %.3g, rejected %lld of %lld intervals\n", plant.x.norm(),
              c.status().rejected_intervals, c.status().intervals);
  EXPECT_TRUE(saw_guard);
  EXPECT_EQ(c.status().change_detections, 0);
  EXPECT_FALSE(c.status().learning);
  EXPECT_EQ(c.gain(), K);
  EXPECT_STREQ(c.diagnostics().phase, "holding");
}

// The same run without the guard (max_condition huge): the settled intervals
// give garbage value functions (docs/interpretations.md#excitation-guard).
TEST(PolicyIteration, WithoutGuardSettledIntervalsRaiseFalseDetections) {
  ExactPlant plant = oscillators_plant(30.0);
  PolicyIterationOptions<double> o;
  o.max_condition = 1e300;
  PI c(plant.B, plant.Q, plant.R, thesis_K0(), o);
  Loop loop{c, plant, 0.165};
  loop.run_until(400.0);
  std::printf("  without guard: detections %lld, not-PD %s\n", c.status().change_detections,
              adastab::to_string(c.status().last_outcome));
  EXPECT_GE(c.status().change_detections, 1);
}

// A state below the noise floor is not used.
TEST(PolicyIteration, NoiseFloorRejectsSmallStates) {
  ExactPlant plant = oscillators_plant(30.0);
  PolicyIterationOptions<double> o;
  o.state_noise_floor = 1.0;  // far above |x| ~ 0.05
  PI c(plant.B, plant.Q, plant.R, thesis_K0(), o);
  Loop loop{c, plant, 0.165};
  loop.run_until(5.0);
  EXPECT_EQ(c.status().last_outcome, IntervalOutcome::StateBelowNoiseFloor);
  EXPECT_EQ(c.status().rejected_intervals, c.status().intervals);
  EXPECT_EQ(c.gain(), thesis_K0());
}

TEST(PolicyIteration, ResetRestoresInitialStateAndIsDeterministic) {
  ExactPlant plant = oscillators_plant(30.0);
  PI c(plant.B, plant.Q, plant.R, thesis_K0());
  Loop loop{c, plant, 0.165};
  loop.run_until(15.0);
  const Mat K = c.gain();
  c.reset();
  EXPECT_EQ(c.gain(), thesis_K0());
  EXPECT_TRUE(c.status().learning);
  EXPECT_EQ(c.status().intervals, 0);
  EXPECT_EQ(c.diagnostics().updates, 0);
  ExactPlant plant2 = oscillators_plant(30.0);
  Loop loop2{c, plant2, 0.165};
  loop2.run_until(15.0);
  EXPECT_EQ(c.gain(), K);
}

// Never NaN: non-finite states, infinite running costs, overflowing states,
// non-increasing times and saturation never produce a non-finite control or
// gain, and the controller recovers.
TEST(PolicyIteration, NeverNaNUnderBadInput) {
  ExactPlant plant = oscillators_plant(30.0);
  PI c(plant.B, plant.Q, plant.R, thesis_K0());
  Vec x = oscillators_x0();
  double t = 0;
  auto step = [&](const Vec& xs, double cost) -> const Vec& {
    const Vec& u = c.update({t, xs, PI::Input::empty(), PI::Input::empty(), cost});
    EXPECT_TRUE(u.allFinite());
    EXPECT_TRUE(c.gain().allFinite());
    EXPECT_TRUE(c.diagnostics().state_gain.allFinite());
    t += 0.165;
    return u;
  };
  step(x, kNaN);
  step(x, 0.01);
  Vec xn = x;
  xn(2) = kNaN;
  step(xn, 0.01);
  EXPECT_EQ(c.diagnostics().fallback_reason, FallbackReason::NonFiniteInput);
  xn(2) = kInf;
  step(xn, 0.01);
  step(x, kInf);
  EXPECT_EQ(c.diagnostics().fallback_reason, FallbackReason::NonFiniteInput);
  step(x, -kInf);
  for (int k = 0; k < 40; ++k) step(Vec::Constant(4, 1e200), kNaN);  // squares overflow
  for (int k = 0; k < 40; ++k) step(Vec::Constant(4, 1e-300), kNaN);  // squares underflow
  for (int k = 0; k < 40; ++k) step(Vec::Zero(4), 0.0);                // no excitation at all
  t -= 1.0;                                                            // time goes backwards
  step(x, 0.01);
  EXPECT_EQ(c.gain(), thesis_K0());
  // Recovery: a clean run from here learns normally.
  ExactPlant p2 = oscillators_plant(30.0);
  p2.t = t;
  Loop loop{c, p2, 0.165};
  loop.run_until(t + 20.0);
  EXPECT_FALSE(c.status().learning);
  EXPECT_LT(rel(c.gain(), care_gain_oracle(oscillators_A(30.0), p2.B, p2.Q, p2.R)), 1e-4);
}

// Saturation makes the applied law non-linear: those intervals are discarded.
TEST(PolicyIteration, SaturatedIntervalsAreDiscarded) {
  ExactPlant plant = oscillators_plant(30.0);
  PI c(plant.B, plant.Q, plant.R, thesis_K0());
  c.set_saturation(Vec::Constant(1, -1e-6), Vec::Constant(1, 1e-6));
  // The exact loop applies -K x, not the clipped control; only the
  // controller's bookkeeping is tested here.
  Loop loop{c, plant, 0.165};
  loop.run_until(10.0);
  EXPECT_EQ(c.status().intervals, 0);
  EXPECT_GT(c.status().discarded_intervals, 0);
  EXPECT_EQ(c.gain(), thesis_K0());
}

TEST(PolicyIteration, UpdateDoesNotAllocate) {
  // Learning, convergence, holding, guard rejections, change detection,
  // not-PD fallback, restarts; both cost paths; plus bad inputs.
  long long allocations = 0;
  for (int measured = 0; measured < 2; ++measured) {
    ExactPlant plant = oscillators_plant(30.0);
    plant.has_jump = true;
    plant.Ts = 30.0;
    plant.A2 = oscillators_A(0.3);
    plant.xr = oscillators_x0();
    PolicyIterationOptions<double> o;
    o.measurements = 12;
    PI c(plant.B, plant.Q, plant.R, thesis_K0(), o);
    Loop loop{c, plant, 0.165};
    loop.measured = measured != 0;
    loop.substeps = measured ? 1 : 5;
    loop.allocations = &allocations;
    loop.run_until(120.0);
    EXPECT_GE(c.status().change_detections, 1);
    EXPECT_GT(c.status().rejected_intervals, 0);
    Vec xn = Vec::Constant(4, kNaN);
    const PI::Input bad(plant.t, xn, PI::Input::empty(), PI::Input::empty(), kInf);
    adastab::test::AllocationScope scope;
    for (int k = 0; k < 100; ++k) c.update(bad);
    allocations += scope.allocations();
    std::printf("  updates %lld, intervals %lld\n", c.diagnostics().updates, c.status().intervals);
  }
  EXPECT_EQ(allocations, 0);
}

TEST(PolicyIteration, ConstructorPreconditionsThrowNamingTheArgument) {
  const Mat B = oscillators_B(), Q = Mat::Identity(4, 4), R = Mat::Identity(1, 1), K0 = thesis_K0();
  auto expect_arg = [](auto&& make, const char* arg) {
    try {
      make();
      ADD_FAILURE() << "no exception for " << arg;
    } catch (const adastab::InvalidArgument& e) {
      EXPECT_EQ(e.argument(), arg) << e.what();
    }
  };
  using O = PolicyIterationOptions<double>;
  auto with = [&](auto f) {
    O o;
    f(o);
    return [=]() { PI c(B, Q, R, K0, o); };
  };
  expect_arg([&] { PI c(Mat(0, 1), Mat(0, 0), R, Mat(1, 0)); }, "B");
  expect_arg([&] { PI c(Mat(4, 0), Q, Mat(0, 0), Mat(0, 4)); }, "B");
  Mat Bn = B;
  Bn(3, 0) = kNaN;
  expect_arg([&] { PI c(Bn, Q, R, K0); }, "B");
  expect_arg([&] { PI c(B, Mat::Identity(3, 3), R, K0); }, "Q");
  Mat Qs = Q;
  Qs(0, 1) = 0.5;  // not symmetric
  expect_arg([&] { PI c(B, Qs, R, K0); }, "Q");
  Mat Qpsd = Q;
  Qpsd(0, 0) = 0;  // only semidefinite: the thesis requires Q > 0
  expect_arg([&] { PI c(B, Qpsd, R, K0); }, "Q");
  Mat Qn = Q;
  Qn(1, 1) = -1;
  expect_arg([&] { PI c(B, Qn, R, K0); }, "Q");
  Mat Qnan = Q;
  Qnan(2, 2) = kNaN;
  expect_arg([&] { PI c(B, Qnan, R, K0); }, "Q");
  expect_arg([&] { PI c(B, Q, Mat::Identity(2, 2), K0); }, "R");
  expect_arg([&] { PI c(B, Q, Mat::Zero(1, 1), K0); }, "R");
  expect_arg([&] { PI c(B, Q, -Mat::Identity(1, 1), K0); }, "R");
  expect_arg([&] { PI c(B, Q, R, Mat::Zero(4, 1)); }, "K0");
  expect_arg([&] { PI c(B, Q, R, Mat::Zero(2, 4)); }, "K0");
  Mat Kn = K0;
  Kn(0, 0) = kInf;
  expect_arg([&] { PI c(B, Q, R, Kn); }, "K0");
  expect_arg(with([](O& o) { o.measurement_spacing = 0; }), "options.measurement_spacing");
  expect_arg(with([](O& o) { o.measurement_spacing = -0.1; }), "options.measurement_spacing");
  expect_arg(with([](O& o) { o.measurement_spacing = kNaN; }), "options.measurement_spacing");
  expect_arg(with([](O& o) { o.measurement_spacing = kInf; }), "options.measurement_spacing");
  expect_arg(with([](O& o) { o.measurements = -1; }), "options.measurements");
  expect_arg(with([](O& o) { o.measurements = 9; }), "options.measurements");
  expect_arg(with([](O& o) { o.eps_stop = 0; }), "options.eps_stop");
  expect_arg(with([](O& o) { o.eps_stop = kNaN; }), "options.eps_stop");
  expect_arg(with([](O& o) { o.eps_start = -1; }), "options.eps_start");
  expect_arg(with([](O& o) { o.eps_start = o.eps_stop; }), "options.eps_start");
  expect_arg(with([](O& o) { o.max_condition = 1; }), "options.max_condition");
  expect_arg(with([](O& o) { o.max_condition = kInf; }), "options.max_condition");
  expect_arg(with([](O& o) { o.state_noise_floor = -1; }), "options.state_noise_floor");
  expect_arg(with([](O& o) { o.state_noise_floor = kNaN; }), "options.state_noise_floor");
  expect_arg(with([](O& o) { o.timing_tolerance = 1; }), "options.timing_tolerance");
  expect_arg(with([](O& o) { o.timing_tolerance = -0.1; }), "options.timing_tolerance");
  EXPECT_THROW(PI(Mat(4, 0), Q, Mat(0, 0), Mat(0, 4)), adastab::DimensionError);
  EXPECT_NO_THROW(PI(B, Q, R, K0));
  // A is never an argument: there is no constructor taking (A, B, Q, R, K0).
  static_assert(!std::is_constructible<PI, Mat, Mat, Mat, Mat, Mat>::value, "A must not be accepted");
}

// Compiles with float (Scalar template), and the default guard scales with eps.
TEST(PolicyIteration, FloatInstantiation) {
  Eigen::MatrixXf B = oscillators_B().cast<float>();
  PolicyIteration<float> c(B, Eigen::MatrixXf::Identity(4, 4), Eigen::MatrixXf::Identity(1, 1),
                           thesis_K0().cast<float>());
  Eigen::VectorXf x = oscillators_x0().cast<float>();
  EXPECT_TRUE(c.update({0.0f, x}).allFinite());
  EXPECT_NEAR(c.options().max_condition, 1e-4f / std::numeric_limits<float>::epsilon(), 1.0f);
}

}  // namespace
