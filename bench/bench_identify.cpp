// Per-sample cost of the sliding AR identifier (Algorithm 3.1) and of one
// batch fit_ar_fpe, for the thesis' (S, n_max) = (220, 3) and (750, 9).
// Reference (issue 3): numpy ~0.1 ms for one QR fit of orders 1..9 on 750 samples.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "adastab/identify/ar_fit.hpp"
#include "adastab/identify/sliding_ar_identifier.hpp"

namespace {

Eigen::VectorXd ar_signal(Eigen::Index N) {
  // AR(3) with roots 0.85, 0.7 +- 0.5i driven by unit white noise.
  std::mt19937_64 rng(1);
  std::normal_distribution<double> nd;
  const double t1 = 2.25, t2 = -1.93, t3 = 0.6290;  // (l-0.85)(l^2-1.4l+0.74)
  Eigen::VectorXd z = Eigen::VectorXd::Zero(N + 500);
  for (Eigen::Index k = 3; k < z.size(); ++k) z(k) = t1 * z(k - 1) + t2 * z(k - 2) + t3 * z(k - 3) + nd(rng);
  return z.tail(N);
}

void BM_SlidingUpdate(benchmark::State& state) {
  adastab::identify::SlidingArOptions<double> o;
  o.capacity = state.range(0);
  o.n_max = state.range(1);
  o.min_samples = std::min<Eigen::Index>(o.capacity, std::max<Eigen::Index>(40, 2 * o.n_max + 1));
  o.compute_spectral_radius = state.range(2) != 0;
  adastab::identify::SlidingArIdentifier<double> id(o);
  const Eigen::VectorXd z = ar_signal(1 << 16);
  Eigen::Index k = 0;
  for (; k < 2 * o.capacity; ++k) id.update(z(k));
  for (auto _ : state) {
    const auto& m = id.update(z(k));
    benchmark::DoNotOptimize(m.theta().data());
    k = (k + 1) & ((1 << 16) - 1);
  }
  state.SetLabel(o.compute_spectral_radius ? "with spectral radius" : "without spectral radius");
}
BENCHMARK(BM_SlidingUpdate)->Args({220, 3, 1})->Args({750, 9, 1})->Args({220, 3, 0})->Args({750, 9, 0})
    ->Unit(benchmark::kMicrosecond);

void BM_FitArFpe(benchmark::State& state) {
  const Eigen::VectorXd z = ar_signal(state.range(0));
  for (auto _ : state) {
    auto f = adastab::identify::fit_ar_fpe(z, state.range(1));
    benchmark::DoNotOptimize(f.theta.data());
  }
}
BENCHMARK(BM_FitArFpe)->Args({220, 3})->Args({750, 9})->Unit(benchmark::kMicrosecond);

}  // namespace
