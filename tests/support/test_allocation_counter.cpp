// The process-wide allocation counter (support/allocation_counter.hpp) sees
// every allocation route: each operator new variant, the C allocator and
// Eigen's dense storage; fixed-size Eigen objects allocate nothing.
#include "support/allocation_counter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdlib>
#include <new>
#include <vector>

namespace {
using adastab::test::AllocationScope;
// Escapes a pointer so that the compiler cannot elide a new/delete pair.
void* volatile g_sink = nullptr;

template <typename F>
long long count(F f) {
  AllocationScope scope;
  f();
  return scope.allocations();
}
struct alignas(64) Aligned {
  double x[8];
};
}  // namespace

TEST(AllocationCounter, OperatorNewVariants) {
  ADASTAB_REQUIRE_ALLOCATION_COUNTER();
  EXPECT_GE(count([] { int* p = new int(3); g_sink = p; delete p; }), 1);
  EXPECT_GE(count([] { int* p = new int[7]; g_sink = p; delete[] p; }), 1);
  EXPECT_GE(count([] { double* p = new (std::nothrow) double(1); g_sink = p; delete p; }), 1);
  EXPECT_GE(count([] { Aligned* p = new Aligned; g_sink = p; delete p; }), 1);
  EXPECT_GE(count([] { Aligned* p = new (std::nothrow) Aligned[3]; g_sink = p; delete[] p; }), 1);
}

TEST(AllocationCounter, CAllocator) {
  ADASTAB_REQUIRE_ALLOCATION_COUNTER();
  EXPECT_EQ(count([] { g_sink = std::malloc(10); std::free(g_sink); }), 1);
  EXPECT_EQ(count([] { g_sink = std::calloc(3, 10); std::free(g_sink); }), 1);
  EXPECT_EQ(count([] { g_sink = std::realloc(nullptr, 10); std::free(g_sink); }), 1);
  EXPECT_EQ(count([] {
              void* p = nullptr;
              if (posix_memalign(&p, 64, 100) == 0) g_sink = p;
              std::free(p);
            }),
            1);
  EXPECT_EQ(count([] { g_sink = aligned_alloc(64, 128); std::free(g_sink); }), 1);
}

TEST(AllocationCounter, EigenDynamicStorageCountedFixedSizeNot) {
  ADASTAB_REQUIRE_ALLOCATION_COUNTER();
  double s = 0;
  EXPECT_GE(count([&] {
              Eigen::MatrixXd m(40, 40);
              m.setOnes();
              s = m.sum();
            }),
            1);
  EXPECT_EQ(s, 1600.0);
  EXPECT_EQ(count([&] {
              Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
              s = m.sum();
            }),
            0);
  EXPECT_EQ(s, 4.0);
  EXPECT_GE(count([] { std::vector<int> v(100); g_sink = v.data(); }), 1);
}
