// Benchmarks of solve_dare / solve_care / solve_dre (linalg/riccati.hpp) on
// the mechanical test systems of the test suites: A = [[0, I], [-K, -C]] with
// random SPD K, C (tests/support/random_systems.hpp), floor(n/2) DOF plus, for
// odd n, one extra stable first-order mode (pole -0.5, random input row);
// discrete systems are the ZOH samples with h = 0.1. Q = I, R = random SPD.
//
// Run: bench_riccati --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Reference (SLICOT SB02OD, median per call, this machine): DARE (12,1)
// 0.24 ms, (60,20) 8.4 ms, (69,20) 11.5 ms, (200,20) 300 ms; scipy
// solve_discrete_are 18 ms at (69,20).
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <random>

#include "adastab/discretize/zoh.hpp"
#include "adastab/linalg/riccati.hpp"
#include "support/random_systems.hpp"

namespace {

using Mat = Eigen::MatrixXd;

struct Problem {
  Mat A, B, Q, R;
};

Problem make(int n, int m, bool discrete) {
  std::mt19937 rng(12345u + static_cast<unsigned>(n * 100 + m));
  const int dof = n / 2;
  const auto ms = adastab::test::mechanical_system(dof, m, rng);
  Mat A = Mat::Zero(n, n), B = Mat::Zero(n, m);
  A.topLeftCorner(2 * dof, 2 * dof) = ms.A;
  B.topRows(2 * dof) = ms.B;
  if (n % 2 == 1) {
    A(n - 1, n - 1) = -0.5;
    B.row(n - 1) = adastab::test::random_gaussian(1, m, rng);
  }
  Problem p;
  if (discrete) {
    const auto d = adastab::discretize::zoh(A, B, 0.1);
    p.A = d.Ad;
    p.B = d.Bd;
  } else {
    p.A = A;
    p.B = B;
  }
  p.Q = Mat::Identity(n, n);
  p.R = adastab::test::random_spd(m, rng);
  return p;
}

void BM_Dare(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), m = static_cast<int>(state.range(1));
  const Problem p = make(n, m, true);
  adastab::linalg::RiccatiOptions<double> o;
  o.check_assumptions = state.range(2) != 0;
  int it = 0, ref = 0;
  double res = 0;
  for (auto _ : state) {
    auto r = adastab::linalg::solve_dare(p.A, p.B, p.Q, p.R, o);
    benchmark::DoNotOptimize(r.P.data());
    it = r.iterations;
    ref = r.refinement_steps;
    res = r.relative_residual;
  }
  state.counters["iterations"] = it;
  state.counters["refinement"] = ref;
  state.counters["residual"] = res;
}

void BM_Care(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), m = static_cast<int>(state.range(1));
  const Problem p = make(n, m, false);
  adastab::linalg::RiccatiOptions<double> o;
  o.check_assumptions = state.range(2) != 0;
  int it = 0, ref = 0;
  double res = 0;
  for (auto _ : state) {
    auto r = adastab::linalg::solve_care(p.A, p.B, p.Q, p.R, o);
    benchmark::DoNotOptimize(r.P.data());
    it = r.iterations;
    ref = r.refinement_steps;
    res = r.relative_residual;
  }
  state.counters["iterations"] = it;
  state.counters["refinement"] = ref;
  state.counters["residual"] = res;
}

void BM_Dre(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), m = static_cast<int>(state.range(1));
  const int T = static_cast<int>(state.range(2));
  const Problem p = make(n, m, true);
  const Mat PT = Mat::Zero(n, n);
  for (auto _ : state) {
    auto r = adastab::linalg::solve_dre(p.A, p.B, p.Q, p.R, T, PT);
    benchmark::DoNotOptimize(r.P0.data());
  }
}

// {n, m, check_assumptions}
#define ADASTAB_RICCATI_SIZES(B)                                                            \
  BENCHMARK(B)->ArgNames({"n", "m", "checks"})->Unit(benchmark::kMillisecond)              \
      ->Args({12, 1, 1})->Args({20, 4, 1})->Args({60, 20, 1})->Args({69, 20, 1})            \
      ->Args({200, 20, 1})->Args({12, 1, 0})->Args({69, 20, 0})->Args({200, 20, 0})

ADASTAB_RICCATI_SIZES(BM_Dare);
ADASTAB_RICCATI_SIZES(BM_Care);
BENCHMARK(BM_Dre)
    ->ArgNames({"n", "m", "steps"})
    ->Unit(benchmark::kMillisecond)
    ->Args({12, 1, 300})
    ->Args({12, 1, 5000})
    ->Args({69, 20, 300})
    ->Args({69, 20, 5000});

}  // namespace
