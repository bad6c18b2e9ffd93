// Benchmarks of adastab::discretize::zoh / zoh_cost and of the PBH checks.
//
// Systems (tests/support/random_systems.hpp, seeded std::mt19937):
//  * n = 12, m = 1: mechanical system, 6 DOF, A = [[0, I], [-K, -C]].
//  * n = 69, m = 20: mechanical system with 34 DOF (68 states) augmented by one
//    integral-action state x_69' = q_1 (integral of the first displacement), so
//    A is 69 x 69 and singular, the case zoh must handle without A^-1.
// h = 0.01 throughout.
#include <benchmark/benchmark.h>

#include <adastab/discretize/zoh.hpp>
#include <adastab/linalg/checks.hpp>
#include <random>

#include "support/random_systems.hpp"

namespace {

using Mat = Eigen::MatrixXd;

adastab::test::MechanicalSystem<double> bench_system(Eigen::Index n, Eigen::Index m) {
  std::mt19937 rng(20240611);
  if (n % 2 == 0) return adastab::test::mechanical_system(n / 2, m, rng);
  const Eigen::Index dof = (n - 1) / 2;
  const auto mech = adastab::test::mechanical_system(dof, m, rng);
  adastab::test::MechanicalSystem<double> s;
  s.A = Mat::Zero(n, n);
  s.A.topLeftCorner(n - 1, n - 1) = mech.A;
  s.A(n - 1, 0) = 1.0;  // integral of the first displacement
  s.B = Mat::Zero(n, m);
  s.B.topRows(n - 1) = mech.B;
  return s;
}

void BM_zoh(benchmark::State& state) {
  const auto sys = bench_system(state.range(0), state.range(1));
  for (auto _ : state) {
    auto r = adastab::discretize::zoh(sys.A, sys.B, 0.01);
    benchmark::DoNotOptimize(r.Ad.data());
    benchmark::DoNotOptimize(r.Bd.data());
  }
}
BENCHMARK(BM_zoh)->Args({12, 1})->Args({12, 20})->Args({69, 20})->Unit(benchmark::kMicrosecond);

void BM_zoh_cost(benchmark::State& state) {
  const auto sys = bench_system(state.range(0), state.range(1));
  const Eigen::Index n = sys.A.rows(), m = sys.B.cols();
  const Mat Q = Mat::Identity(n, n), R = Mat::Identity(m, m);
  for (auto _ : state) {
    auto r = adastab::discretize::zoh_cost(sys.A, sys.B, Q, R, 0.01);
    benchmark::DoNotOptimize(r.Qd.data());
  }
}
BENCHMARK(BM_zoh_cost)->Args({12, 1})->Args({69, 20})->Unit(benchmark::kMicrosecond);

void BM_is_controllable(benchmark::State& state) {
  const auto sys = bench_system(state.range(0), state.range(1));
  const auto d = adastab::discretize::zoh(sys.A, sys.B, 0.01);
  for (auto _ : state) benchmark::DoNotOptimize(adastab::linalg::is_controllable(d.Ad, d.Bd));
}
BENCHMARK(BM_is_controllable)->Args({12, 1})->Args({69, 20})->Unit(benchmark::kMicrosecond);

void BM_is_stabilizable(benchmark::State& state) {
  const auto sys = bench_system(state.range(0), state.range(1));
  const auto d = adastab::discretize::zoh(sys.A, sys.B, 0.01);
  for (auto _ : state) benchmark::DoNotOptimize(adastab::linalg::is_stabilizable(d.Ad, d.Bd));
}
BENCHMARK(BM_is_stabilizable)->Args({12, 1})->Args({69, 20})->Unit(benchmark::kMicrosecond);

void BM_gelfand_bound(benchmark::State& state) {
  std::mt19937 rng(1);
  const Mat A = adastab::test::random_gaussian(state.range(0), state.range(0), rng);
  for (auto _ : state) benchmark::DoNotOptimize(adastab::linalg::gelfand_bound(A, 8));
}
BENCHMARK(BM_gelfand_bound)->Arg(12)->Arg(69)->Unit(benchmark::kMicrosecond);

void BM_spectral_radius(benchmark::State& state) {
  std::mt19937 rng(1);
  const Mat A = adastab::test::random_gaussian(state.range(0), state.range(0), rng);
  for (auto _ : state) benchmark::DoNotOptimize(adastab::linalg::spectral_radius(A));
}
BENCHMARK(BM_spectral_radius)->Arg(12)->Arg(69)->Unit(benchmark::kMicrosecond);

}  // namespace
