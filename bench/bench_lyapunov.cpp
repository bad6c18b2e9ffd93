// Benchmarks for the Bartels-Stewart solvers on random mechanical systems as in
// tests/linalg: Lyapunov (continuous A) and Stein (A_d = expm(h A)) at n = 12,
// 69, 200, and the controllers' Sylvester case (n, m) = (69, 9) with the Schur
// form of the big operand reused. n = 69 is odd: a 34-DOF system augmented
// with one first-order state (a stable actuator pole driven through B),
// i.e. A = [[A_mech, b], [0, -2]].
//
// Reference (SLICOT SB03MD, Lyapunov of order 69, this kind of machine): ~1.3 ms.
// Run: bench_lyapunov --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "adastab/linalg/lyapunov.hpp"
#include "adastab/linalg/stein.hpp"
#include "adastab/linalg/sylvester.hpp"
#include "support/random_systems.hpp"

namespace {

using Eigen::Index;
using Eigen::MatrixXd;

MatrixXd continuous_system(Index n, unsigned seed) {
  std::mt19937 rng(seed);
  const Index dof = n / 2;
  const auto sys = adastab::test::mechanical_system(dof, 1, rng);
  if (n % 2 == 0) return sys.A;
  MatrixXd A = MatrixXd::Zero(n, n);
  A.topLeftCorner(n - 1, n - 1) = sys.A;
  A.topRightCorner(n - 1, 1) = sys.B;
  A(n - 1, n - 1) = -2.0;
  return A;
}

void BM_Lyapunov(benchmark::State& state) {
  const Index n = state.range(0);
  const MatrixXd A = continuous_system(n, 1000 + unsigned(n));
  const MatrixXd Q = MatrixXd::Identity(n, n);
  for (auto _ : state) {
    MatrixXd X = adastab::linalg::solve_lyapunov(A, Q);
    benchmark::DoNotOptimize(X.data());
  }
}

void BM_Stein(benchmark::State& state) {
  const Index n = state.range(0);
  const MatrixXd A = (0.05 * continuous_system(n, 2000 + unsigned(n))).exp();
  const MatrixXd Q = MatrixXd::Identity(n, n);
  for (auto _ : state) {
    MatrixXd X = adastab::linalg::solve_stein(A, Q);
    benchmark::DoNotOptimize(X.data());
  }
}

// The solve after the factorisation: what a controller pays per update when
// it caches the Schur form of its closed-loop matrix.
void BM_LyapunovReusedFactor(benchmark::State& state) {
  const Index n = state.range(0);
  const MatrixXd A = continuous_system(n, 1000 + unsigned(n));
  const MatrixXd Q = MatrixXd::Identity(n, n);
  const adastab::linalg::RealSchurFactor<double> f(A);
  for (auto _ : state) {
    MatrixXd X = adastab::linalg::solve_lyapunov(f, Q);
    benchmark::DoNotOptimize(X.data());
  }
}

void BM_RealSchur(benchmark::State& state) {
  const Index n = state.range(0);
  const MatrixXd A = continuous_system(n, 1000 + unsigned(n));
  for (auto _ : state) {
    adastab::linalg::RealSchurFactor<double> f(A);
    benchmark::DoNotOptimize(f.T().data());
  }
}

// Sylvester A' X + X F = C with the 69 x 69 closed-loop operand factored once
// and a 9 x 9 disturbance model F factored per call (the controllers' case).
void BM_SylvesterReused_69x9(benchmark::State& state) {
  const Index n = 69, m = 9;
  std::mt19937 rng(3000);
  const MatrixXd A = continuous_system(n, 3001);
  const MatrixXd F = 0.5 * adastab::test::random_gaussian(m, m, rng) - 2.0 * MatrixXd::Identity(m, m);
  const MatrixXd C = adastab::test::random_gaussian(n, m, rng);
  const adastab::linalg::RealSchurFactor<double> fa(MatrixXd(A.transpose()));
  for (auto _ : state) {
    MatrixXd X = adastab::linalg::solve_sylvester(fa, F, C);
    benchmark::DoNotOptimize(X.data());
  }
}

void BM_SylvesterFresh_69x9(benchmark::State& state) {
  const Index n = 69, m = 9;
  std::mt19937 rng(3000);
  const MatrixXd A = continuous_system(n, 3001);
  const MatrixXd F = 0.5 * adastab::test::random_gaussian(m, m, rng) - 2.0 * MatrixXd::Identity(m, m);
  const MatrixXd C = adastab::test::random_gaussian(n, m, rng);
  const MatrixXd At = A.transpose();
  for (auto _ : state) {
    MatrixXd X = adastab::linalg::solve_sylvester(At, F, C);
    benchmark::DoNotOptimize(X.data());
  }
}

}  // namespace

BENCHMARK(BM_Lyapunov)->Arg(12)->Arg(69)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Stein)->Arg(12)->Arg(69)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RealSchur)->Arg(12)->Arg(69)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LyapunovReusedFactor)->Arg(12)->Arg(69)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SylvesterReused_69x9)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SylvesterFresh_69x9)->Unit(benchmark::kMicrosecond);
