// LyapunovSwitching::update() on the beam under a moving load (thesis Sec. 5.3):
// n = 10 (5 modes), m = 4 dampers, n_z = 10 (MovingLoadModel, gamma = [p, v]).
//   LyapunovSwitching/Structured/10/4/10  cached P11 + per-update Sylvester (n x n_z)
//   LyapunovSwitching/Naive/10/4/10       full augmented Lyapunov of order 20 per update
// Each iteration is one update with a new state and a new (p, v): the model,
// its Schur form and P12 change every time (no caching across iterations
// besides what the controller itself caches).
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "adastab/control/lyapunov_switching.hpp"

namespace {
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

struct Beam {
  Mat A, Bz, Q;
  std::vector<Mat> B;
  Vec c_min, c_max;
};

// Eqs. (5.72)-(5.79) in physical damper units (u_j = c_j in N s/m):
// A = [[0, I], [-K/mu, 0]], B_j = [[0, 0], [0, -(2/L) G_j / mu]].
// Supports at 0.205, 0.41, 0.615, 0.82 L: no support at a node of mode 5, so
// A + sum c_j B_j is Hurwitz (docs/interpretations.md#beam-support-positions: with 0.2, ..., 0.8 L the
// fifth mode is undamped and Assumption 3.5 fails).
Beam make_beam() {
  const int modes = 5;
  const double L = 120.0, mu = 1.38e3, EI = 616e6, pi = EIGEN_PI;
  const double k = 0.05 * 48 * EI / (L * L * L);
  const double a[4] = {0.205 * L, 0.41 * L, 0.615 * L, 0.82 * L};
  Beam b;
  Mat Gsum = Mat::Zero(modes, modes);
  for (double aj : a) {
    Vec g(modes);
    for (int l = 1; l <= modes; ++l) g(l - 1) = std::sin(l * pi * aj / L);
    const Mat G = g * g.transpose();
    Gsum += G;
    Mat Bj = Mat::Zero(10, 10);
    Bj.bottomRightCorner(modes, modes) = -(2.0 / L) * G / mu;
    b.B.push_back(Bj);
  }
  Mat H4 = Mat::Zero(modes, modes);
  for (int l = 1; l <= modes; ++l) H4(l - 1, l - 1) = std::pow(double(l), 4);
  const Mat K = EI * std::pow(pi / L, 4) * H4 + 2 * k / L * Gsum;
  b.A = Mat::Zero(10, 10);
  b.A.topRightCorner(modes, modes).setIdentity();
  b.A.bottomLeftCorner(modes, modes) = -K / mu;
  b.Bz = Mat::Identity(10, 10);
  b.Q = Mat::Zero(10, 10);
  b.Q.topLeftCorner(modes, modes).diagonal().setConstant(2.0 / L);
  b.c_min = Vec::Constant(4, 8e3);
  b.c_max = Vec::Constant(4, 8e5);
  return b;
}

void run(benchmark::State& state, adastab::LyapunovSwitchingPath path) {
  const Beam b = make_beam();
  auto load = std::make_shared<adastab::identify::MovingLoadModel<double>>(5, 120.0, 1.38e3, -5000 * 9.81);
  adastab::LyapunovSwitchingOptions<double> opt;
  opt.alpha_margin = 0.05;
  opt.path = path;
  adastab::LyapunovSwitching<double> ctrl(b.A, b.B, b.Bz, b.c_min, b.c_max, b.Q, b.c_max, load, opt);
  const int N = 256;
  std::mt19937 rng(42);
  std::normal_distribution<double> nd(0.0, 1e-2);
  Mat xs(10, N), gs(2, N);
  for (int k = 0; k < N; ++k) {
    for (int i = 0; i < 10; ++i) xs(i, k) = nd(rng);
    gs(0, k) = 119.0 * k / N;             // position along the beam
    gs(1, k) = 5.0 + 10.0 * k / N;        // speed
  }
  int k = 0;
  for (auto _ : state) {
    const Vec& u = ctrl.update({0.01 * k, xs.col(k), adastab::ControllerInput<double>::empty(), gs.col(k)});
    benchmark::DoNotOptimize(u.data());
    k = (k + 1) % N;
  }
  if (ctrl.diagnostics().fallback_count != 0) state.SkipWithError("fallback law used");
}

const bool registered = [] {
  benchmark::RegisterBenchmark("LyapunovSwitching/Structured/10/4/10", run,
                               adastab::LyapunovSwitchingPath::Structured);
  benchmark::RegisterBenchmark("LyapunovSwitching/Naive/10/4/10", run, adastab::LyapunovSwitchingPath::Naive);
  return true;
}();
}  // namespace
