// The sliding identifier allocates nothing per sample after construction
// (issue 3 item 3). Two counters, both local to this translation unit:
//  * global operator new/delete are replaced by counting versions (std
//    containers, exceptions' strings, ...);
//  * Eigen allocates dense storage with std::malloc, not operator new, so
//    EIGEN_RUNTIME_NO_MALLOC is enabled and its "malloc forbidden" assertion is
//    redirected to a counter (works with NDEBUG, unlike eigen_assert).
// GCC pairs the replaced operator new/delete with malloc/free after inlining
// and reports a (false) mismatch; both sides here are malloc/free.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
std::atomic<long> g_eigen_violations{0};
}  // namespace

#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x)                        \
  do {                                         \
    if (!(x)) ++g_eigen_violations;            \
  } while (false)

#include <gtest/gtest.h>

#include "adastab/identify/multi_channel.hpp"
#include "adastab/identify/sliding_ar_identifier.hpp"

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using adastab::identify::MultiChannelArIdentifier;
using adastab::identify::SlidingArIdentifier;
using adastab::identify::SlidingArOptions;

namespace {
// Deterministic signal whose character (and hence the selected order and the
// Schur sizes) changes; includes zero stretches, a constant and a spike.
double signal(long k) {
  const long seg = (k / 1500) % 4;
  if (seg == 1) return 2.0;
  if (seg == 3 && k % 1500 < 300) return 0.0;
  const double noise = std::sin(12.9898 * double(k)) * 43758.5453;
  return std::sin(0.3 * double(k)) + 0.5 * std::sin(1.7 * double(k)) + 0.1 * (noise - std::floor(noise)) +
         (k % 2500 == 7 ? 1e9 : 0.0);
}
}  // namespace

TEST(SlidingArAllocation, NoHeapAllocationPerSampleInSteadyState) {
  for (auto [S, n] : {std::pair<long, long>{220, 3}, {750, 9}}) {
    SlidingArOptions<double> o;
    o.capacity = S;
    o.min_samples = 2 * n + 1;
    o.n_max = n;
    SlidingArIdentifier<double> id(o);
    for (long k = 0; k < 2 * S; ++k) id.update(signal(k));  // warm-up
    const long before = g_allocations.load(), eigen_before = g_eigen_violations.load();
    double sink = 0;
    Eigen::internal::set_is_malloc_allowed(false);
    for (long k = 2 * S; k < 2 * S + 12000; ++k) {
      const auto& m = id.update(signal(k));
      sink += m.spectral_radius() + m.theta().sum() + m.x_z0().sum() + m.A_z().sum();
    }
    Eigen::internal::set_is_malloc_allowed(true);
    EXPECT_EQ(g_allocations.load() - before, 0) << "S=" << S << " n_max=" << n;
    EXPECT_EQ(g_eigen_violations.load() - eigen_before, 0) << "S=" << S << " n_max=" << n;
    EXPECT_TRUE(std::isfinite(sink));
    EXPECT_GT(id.recomputations(), 10);
  }
}

TEST(SlidingArAllocation, MultiChannelNoHeapAllocationPerSample) {
  SlidingArOptions<double> o;
  MultiChannelArIdentifier<double> mc(2, o);
  Eigen::Vector2d z;
  for (long k = 0; k < 500; ++k) {
    z << signal(k), signal(k + 777);
    mc.update(z);
  }
  const long before = g_allocations.load(), eigen_before = g_eigen_violations.load();
  Eigen::internal::set_is_malloc_allowed(false);
  for (long k = 500; k < 8000; ++k) {
    z << signal(k), signal(k + 777);
    mc.update(z);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_EQ(g_eigen_violations.load() - eigen_before, 0);
  EXPECT_TRUE(mc.ready());
}

TEST(SlidingArAllocation, CountersSeeAllocations) {
  const long before = g_allocations.load();
  SlidingArIdentifier<double> id(SlidingArOptions<double>{});
  EXPECT_GT(g_allocations.load() - before, 0);
  const long eigen_before = g_eigen_violations.load();
  Eigen::internal::set_is_malloc_allowed(false);
  Eigen::VectorXd v(17);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_GT(g_eigen_violations.load() - eigen_before, 0);
  EXPECT_EQ(v.size(), 17);
}
