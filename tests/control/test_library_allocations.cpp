// The allocation counter sees allocations made inside the compiled library
// (src/), not only in the test's own translation unit: the documented
// allocating path of ArLqrInfinite -- AlphaPolicy::Exact solving a DARE for a
// new alpha inside update() (linalg::solve_dare, compiled in src/linalg/) -- is
// counted, while the Cached path of the same controller on the same data is
// allocation-free. Without a process-wide counter the first expectation fails.
#include <gtest/gtest.h>

#include <random>

#include "adastab/control/ar_lqr_infinite.hpp"
#include "control/ar_lqr_test_support.hpp"
#include "support/allocation_counter.hpp"
#include "support/random_systems.hpp"

namespace {
using adastab::control::AlphaPolicy;
using adastab::control::ArLqrInfinite;
using adastab::control::ArLqrInfiniteOptions;
using adastab::test::AllocationScope;
using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;

// Runs `steps` updates on a disturbance with an AR pole outside the unit
// circle (rho = 1.03 > beta: alpha < 1 is needed); returns the allocations
// counted around update() and the DARE solves the controller made inside it.
std::pair<long long, long long> run(AlphaPolicy policy, int steps) {
  std::mt19937 rng(7);
  const auto plant = adastab::test::random_plant(2, 1, 1, 0.05, rng);
  ArLqrInfiniteOptions<double> o;
  o.identifier = {adastab::test::id_opts(3, 10, 40)};
  o.alpha_policy = policy;
  ArLqrInfinite<double> ctl(plant, Mat::Identity(4, 4), Mat::Identity(1, 1), o);
  adastab::test::ArSignal sig({{0.9, 0.0}, std::polar(1.03, 0.4)}, 0.01);
  Vec x(4), z(1);
  long long allocations = 0;
  for (int k = 0; k < steps; ++k) {
    z << sig.next(rng);
    x = adastab::test::random_gaussian<double>(4, 1, rng);
    AllocationScope scope;
    const Vec& u = ctl.update({0.05 * k, x, z});
    allocations += scope.allocations();
    EXPECT_TRUE(u.allFinite());
  }
  return {allocations, ctl.update_solves()};
}
}  // namespace

TEST(LibraryAllocations, ExactPolicyDareInsideTheLibraryIsCounted) {
  ADASTAB_REQUIRE_ALLOCATION_COUNTER();
  const auto [allocations, solves] = run(AlphaPolicy::Exact, 200);
  ASSERT_GT(solves, 0) << "the scenario must make the Exact policy solve a DARE in update()";
  EXPECT_GT(allocations, solves) << "a DARE solve allocates its workspace: the counter must see it";
}

TEST(LibraryAllocations, CachedPolicySameScenarioIsAllocationFree) {
  ADASTAB_REQUIRE_ALLOCATION_COUNTER();
  const auto [allocations, solves] = run(AlphaPolicy::Cached, 200);
  EXPECT_EQ(solves, 0);
  EXPECT_EQ(allocations, 0);
}
