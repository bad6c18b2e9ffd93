// update() of the AR-LQR controllers (Sec. 3.2, 3.3), structured and naive,
// in steady state (identifier ready and its window full). Names:
//   ArLqrInfinite/<Structured|Naive>/<n>/<m>/<n_z>
//   ArLqrFinite/<Structured|Naive>/<n>/<m>/<n_z>/<i_T>
// (n, m, n_z) = (60, 20, 9): the building (random damped 30-DOF mechanical
// plant, 20 inputs, AR orders up to 9, S = 400, S_min = 100); (9, 1, 3): the
// drill string (random stable 9-state plant, 1 input, AR orders up to 3,
// S = 220, S_min = 40). The disturbance is noise-free and has exactly n_z
// AR poles on the unit circle (a constant plus sinusoids at normalised
// frequencies 0.3, 0.7, 1.3, 2.1 rad/sample), so the identified order is n_z
// and rho = 1 (alpha <= beta: the shifted law is exercised).
// Each iteration = one update(): identification (Algorithm 3.1) + gain + control.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "adastab/control/ar_lqr_finite.hpp"
#include "adastab/control/ar_lqr_infinite.hpp"
#include "support/random_systems.hpp"

namespace {
using adastab::control::ArLqrFinite;
using adastab::control::ArLqrFiniteOptions;
using adastab::control::ArLqrInfinite;
using adastab::control::ArLqrInfiniteOptions;
using adastab::control::ArLqrPath;
using adastab::control::DiscretePlant;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

DiscretePlant<double> bench_plant(int n, int m) {
  std::mt19937 rng(2024u + static_cast<unsigned>(n * 100 + m));
  Mat A, B;
  if (n % 2 == 0) {
    auto sys = adastab::test::mechanical_system<double>(n / 2, m, rng);
    A = sys.A;
    B = sys.B;
  } else {
    // A random stable system of odd order: shift a Gaussian matrix left.
    A = 0.5 * adastab::test::random_gaussian<double>(n, n, rng);
    Eigen::EigenSolver<Mat> es(A, false);
    A.diagonal().array() -= es.eigenvalues().real().maxCoeff() + 0.5;
    B = adastab::test::random_gaussian<double>(n, m, rng);
  }
  const Mat Bz = adastab::test::random_gaussian<double>(n, 1, rng);
  return DiscretePlant<double>::from_continuous(A, B, Bz, n >= 60 ? 0.02 : 0.01);
}

// Noise-free signal with exactly nz AR poles on the unit circle: a constant
// (odd nz) plus nz/2 sinusoids at well-separated normalised frequencies, so
// that the AR(nz) regression is well conditioned.
double signal(int nz, long long k) {
  const double kk = static_cast<double>(k);
  double z = (nz % 2 == 1) ? 0.3 : 0.0;
  const double w[] = {0.3, 0.7, 1.3, 2.1, 2.7};
  for (int j = 0; j < nz / 2; ++j) z += std::sin(w[j] * kk + 0.3 * j) / (1 + j);
  return z;
}

adastab::identify::SlidingArOptions<double> id_options(int nz, int n) {
  adastab::identify::SlidingArOptions<double> o;
  o.n_max = nz;
  o.min_samples = n >= 60 ? 100 : 40;
  o.capacity = n >= 60 ? 400 : 220;
  return o;
}

// A controller plus its sample counter; warmed up once (until the
// identifier's window is full; for the naive paths only until it is ready,
// since every naive update solves the full augmented problem).
template <typename Ctrl>
struct Bench {
  std::unique_ptr<Ctrl> ctl;
  long long k = 0;
  bool warm = false;
};

template <typename Ctrl>
void run(benchmark::State& st, Bench<Ctrl>& b, int n, int nz, bool naive) {
  Ctrl& ctl = *b.ctl;
  std::mt19937 rng(7);
  const Vec x = adastab::test::random_gaussian<double>(n, 1, rng);
  Vec z(1);
  if (!b.warm) {
    const auto& id = ctl.identifier().channel(0);
    const long long warm = naive ? id.options().min_samples + 1 : id.capacity() + 5;
    for (; b.k < warm; ++b.k) {
      z << signal(nz, b.k);
      ctl.update({0.01 * b.k, x, z});
    }
    b.warm = true;
  }
  const long long f0 = ctl.diagnostics().fallback_count;
  for (auto _ : st) {
    z << signal(nz, b.k);
    const Vec& u = ctl.update({0.01 * b.k, x, z});
    benchmark::DoNotOptimize(u.data());
    ++b.k;
  }
  const auto& d = ctl.diagnostics();
  st.counters["nz"] = d.ar_order;
  st.counters["alpha"] = d.alpha;
  st.counters["fallbacks"] = static_cast<double>(d.fallback_count - f0);
  st.counters["worst_us"] = d.worst_update_seconds * 1e6;
}

void bench_infinite(benchmark::State& st, int n, int m, int nz, ArLqrPath path) {
  static Bench<ArLqrInfinite<double>> cache[2][2];
  const int size = n >= 60 ? 1 : 0, p = path == ArLqrPath::Naive ? 1 : 0;
  auto& b = cache[size][p];
  if (!b.ctl) {
    ArLqrInfiniteOptions<double> o;
    o.identifier = {id_options(nz, n)};
    o.path = path;
    const auto plant = bench_plant(n, m);
    b.ctl = std::make_unique<ArLqrInfinite<double>>(plant, Mat::Identity(n, n), Mat::Identity(m, m), o);
  }
  run(st, b, n, nz, path == ArLqrPath::Naive);
}

void bench_finite(benchmark::State& st, int n, int m, int nz, int iT, ArLqrPath path) {
  static Bench<ArLqrFinite<double>> cache[2][2];
  const int size = n >= 60 ? 1 : 0, p = path == ArLqrPath::Naive ? 1 : 0;
  auto& b = cache[size][p];
  if (!b.ctl) {
    ArLqrFiniteOptions<double> o;
    o.identifier = {id_options(nz, n)};
    o.horizon = iT;
    o.path = path;
    const auto plant = bench_plant(n, m);
    b.ctl = std::make_unique<ArLqrFinite<double>>(plant, Mat::Identity(n, n), Mat::Identity(m, m), o);
  }
  run(st, b, n, nz, path == ArLqrPath::Naive);
}

const bool registered = [] {
  for (ArLqrPath path : {ArLqrPath::Structured, ArLqrPath::Naive}) {
    const std::string p = path == ArLqrPath::Structured ? "Structured" : "Naive";
    benchmark::RegisterBenchmark(("ArLqrInfinite/" + p + "/60/20/9").c_str(), bench_infinite, 60, 20, 9, path)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("ArLqrInfinite/" + p + "/9/1/3").c_str(), bench_infinite, 9, 1, 3, path)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("ArLqrFinite/" + p + "/9/1/3/300").c_str(), bench_finite, 9, 1, 3, 300, path)
        ->Unit(benchmark::kMicrosecond);
    auto* b = benchmark::RegisterBenchmark(("ArLqrFinite/" + p + "/60/20/9/5000").c_str(), bench_finite, 60, 20, 9,
                                           5000, path);
    b->Unit(benchmark::kMicrosecond);
    if (path == ArLqrPath::Naive) b->Iterations(2);  // seconds per update
  }
  return true;
}();

}  // namespace
