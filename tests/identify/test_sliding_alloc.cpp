// The sliding identifier allocates nothing per sample after construction
// (issue 3 item 3). Counted with support/allocation_counter.hpp: every heap
// allocation of the process (malloc family, hence operator new and Eigen's
// storage), the compiled library included.
#include <gtest/gtest.h>

#include <cmath>

#include "adastab/identify/multi_channel.hpp"
#include "adastab/identify/sliding_ar_identifier.hpp"
#include "support/allocation_counter.hpp"

using adastab::test::AllocationScope;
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
    AllocationScope scope;
    double sink = 0;
    for (long k = 2 * S; k < 2 * S + 12000; ++k) {
      const auto& m = id.update(signal(k));
      sink += m.spectral_radius() + m.theta().sum() + m.x_z0().sum() + m.A_z().sum();
    }
    EXPECT_EQ(scope.allocations(), 0) << "S=" << S << " n_max=" << n;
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
  AllocationScope scope;
  for (long k = 500; k < 8000; ++k) {
    z << signal(k), signal(k + 777);
    mc.update(z);
  }
  EXPECT_EQ(scope.allocations(), 0);
  EXPECT_TRUE(mc.ready());
}

TEST(SlidingArAllocation, CounterSeesAllocations) {
  ADASTAB_REQUIRE_ALLOCATION_COUNTER();
  {
    AllocationScope scope;
    SlidingArIdentifier<double> id(SlidingArOptions<double>{});
    EXPECT_GT(scope.allocations(), 0);
  }
  AllocationScope scope;
  Eigen::VectorXd v(17);
  EXPECT_GT(scope.allocations(), 0);
  EXPECT_EQ(v.size(), 17);
}
