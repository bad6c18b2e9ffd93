// Policy iteration (thesis Algorithm 4.1): one adaptation = the update() that
// closes an adaptation interval, i.e. the value-function least-squares
// identification (Eqs. (4.35)-(4.39), (5.103)), the excitation guard and the
// policy update K = R^-1 B' P (Eq. (4.17)).
//
//   PolicyIteration/Structured/<n>/1/0   the library's update() (preallocated,
//                                        column-pivoted QR, no allocation)
//   PolicyIteration/Naive/<n>/1/0        Eq. (5.103) literally: build
//                                        Gamma(t_i) - Gamma(t_i + dt) afresh,
//                                        theta = pinv(.) q by SVD, P, K (allocating)
//
// Data: one interval of the exact closed loop (K0) of the Sec. 5.4 oscillators
// (n = 4) or of a chain of masses (n = 8, 12), N = n(n+1)/2 rows. Each
// iteration replays the first N samples untimed (PauseTiming) after reset();
// only the interval-closing update is timed. PolicyIteration/TimerOverhead is
// the cost of the Pause/Resume pair per iteration, included in the
// Structured figures. Read the CPU column on a shared machine (wall time
// includes steal).
#include <benchmark/benchmark.h>

#include <string>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "adastab/control/policy_iteration.hpp"

namespace {
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using PI = adastab::PolicyIteration<double>;

struct IntervalData {
  Mat B, Q, R, K0;
  std::vector<Vec> x;       // N + 1 states
  std::vector<double> q;    // cost over [t_{k-1}, t_k], q[0] unused (NaN)
  double dt = 0.165;
};

// Chain of n/2 unit masses between walls (springs k, the last k3), force on
// the last mass; n = 4 with k3 = 30 is the Sec. 5.4 plant.
IntervalData make_data(int n) {
  const int d = n / 2;
  Mat K = Mat::Zero(d, d);
  for (int i = 0; i < d; ++i) {
    K(i, i) = 2.0;
    if (i + 1 < d) K(i, i + 1) = K(i + 1, i) = -1.0;
  }
  K(d - 1, d - 1) = 1.0 + 30.0;
  Mat A = Mat::Zero(n, n);
  A.topRightCorner(d, d).setIdentity();
  A.bottomLeftCorner(d, d) = -K;
  IntervalData D;
  D.B = Mat::Zero(n, 1);
  D.B(n - 1, 0) = 1.0;
  D.Q = Mat::Identity(n, n);
  D.R = Mat::Identity(1, 1);
  D.K0 = Mat::Zero(1, n);
  D.K0(0, n - 1) = 4.0;  // the thesis' damping law (5.104), u = -K0 x
  const Mat Acl = A - D.B * D.K0;
  const Mat W = D.Q + D.K0.transpose() * D.R * D.K0;
  Mat M = Mat::Zero(2 * n, 2 * n);
  M.topLeftCorner(n, n) = -Acl.transpose();
  M.topRightCorner(n, n) = W;
  M.bottomRightCorner(n, n) = Acl;
  const Mat E = (M * D.dt).exp();
  const Mat Phi = E.bottomRightCorner(n, n);
  const Mat Wd = Phi.transpose() * E.topRightCorner(n, n);
  Vec x = Vec::Zero(n);
  x(0) = 5e-2;
  x(d) = 1e-2;
  const int N = n * (n + 1) / 2;
  D.q.push_back(std::numeric_limits<double>::quiet_NaN());
  for (int k = 0; k <= N; ++k) {
    D.x.push_back(x);
    if (k < N) {
      D.q.push_back(x.dot(Wd * x));
      x = Phi * x;
    }
  }
  return D;
}

void BM_Structured(benchmark::State& state, int n) {
  const IntervalData D = make_data(n);
  adastab::PolicyIterationOptions<double> o;
  o.max_condition = 1e300;  // time the full path (solve + improvement) whatever the data
  PI c(D.B, D.Q, D.R, D.K0, o);
  const int N = static_cast<int>(c.measurements());
  long long improved = 0;
  for (auto _ : state) {
    state.PauseTiming();
    c.reset();
    for (int k = 0; k < N; ++k) c.update({k * D.dt, D.x[k], PI::Input::empty(), PI::Input::empty(), D.q[k]});
    const PI::Input last(N * D.dt, D.x[N], PI::Input::empty(), PI::Input::empty(), D.q[N]);
    state.ResumeTiming();
    benchmark::DoNotOptimize(c.update(last).data());
  }
  improved = c.status().last_outcome == adastab::IntervalOutcome::Improved;
  state.counters["improved"] = double(improved);  // 1: the last adaptation improved the policy
  state.counters["cond"] = c.status().last_condition;
}

// Eq. (5.103) as printed: theta = (Gamma(t_i) - Gamma(t_i + dt))^+ q, then
// P and K = R^-1 B' P, with ordinary allocating Eigen code.
void BM_Naive(benchmark::State& state, int n) {
  const IntervalData D = make_data(n);
  const int p = n * (n + 1) / 2, N = p;
  Mat K;
  for (auto _ : state) {
    Mat G(N, p);
    Vec q(N);
    for (int j = 0; j < N; ++j) {
      int c = 0;
      for (int b = 0; b < n; ++b)
        for (int a = 0; a <= b; ++a, ++c) G(j, c) = D.x[j](a) * D.x[j](b) - D.x[j + 1](a) * D.x[j + 1](b);
      q(j) = D.q[j + 1];
    }
    const Mat Gp = G.completeOrthogonalDecomposition().pseudoInverse();
    const Vec theta = Gp * q;
    Mat P(n, n);
    int c = 0;
    for (int b = 0; b < n; ++b)
      for (int a = 0; a <= b; ++a, ++c) P(a, b) = P(b, a) = (a == b) ? theta(c) : 0.5 * theta(c);
    K = D.R.inverse() * D.B.transpose() * P;
    benchmark::DoNotOptimize(K.data());
  }
}

}  // namespace

// Registered by name (no "/<arg>" suffix) so that scripts can select them.
namespace {
const bool registered = [] {
  for (int n : {4, 8}) {
    const std::string dims = std::to_string(n) + "/1/0";
    benchmark::RegisterBenchmark(("PolicyIteration/Structured/" + dims).c_str(),
                                 [n](benchmark::State& s) { BM_Structured(s, n); });
    benchmark::RegisterBenchmark(("PolicyIteration/Naive/" + dims).c_str(),
                                 [n](benchmark::State& s) { BM_Naive(s, n); });
  }
  // The cost of the PauseTiming()/ResumeTiming() pair included in the
  // Structured figures (subtract it).
  benchmark::RegisterBenchmark("PolicyIteration/TimerOverhead", [](benchmark::State& s) {
    for (auto _ : s) {
      s.PauseTiming();
      s.ResumeTiming();
    }
  });
  return true;
}();
}  // namespace
