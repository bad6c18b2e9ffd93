// Counts heap allocations so that a test can prove a hot path allocates
// nothing. Two sources are counted:
//  * global operator new/new[] (std containers, strings, exceptions): replaced
//    here by counting versions;
//  * Eigen's dense storage, which is allocated with std::malloc and so never
//    reaches operator new: EIGEN_RUNTIME_NO_MALLOC is enabled and Eigen's
//    "heap allocation is forbidden" assertion is redirected to a counter while
//    an AllocationScope is alive (works with NDEBUG). As a consequence every
//    other eigen_assert of the translation unit is enabled as well; a failing
//    one aborts outside a scope and is counted separately inside it.
//
// Include it FIRST in exactly ONE translation unit of a test executable
// (before any Eigen or adastab header): it replaces the global operator
// new/delete and must see Eigen's headers after itself. A file that defines
// its own EIGEN_RUNTIME_NO_MALLOC/eigen_assert before including it keeps its
// own Eigen counting; then only operator new is counted here.
#pragma once

// GCC pairs the replaced operator new/delete with malloc/free after inlining
// and reports a false mismatch (an error under -Werror); both sides here are
// malloc/free. The state must hold at the inlining sites, hence file-wide.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

namespace adastab::test {
inline std::atomic<long long>& allocation_count() {
  static std::atomic<long long> count{0};
  return count;
}
inline std::atomic<long long>& eigen_malloc_count() {
  static std::atomic<long long> count{0};
  return count;
}
inline std::atomic<long long>& eigen_assert_failures() {
  static std::atomic<long long> count{0};
  return count;
}
inline std::atomic<int>& scope_depth() {
  static std::atomic<int> depth{0};
  return depth;
}
inline void eigen_assertion_failed(const char* expr, const char* file, int line) {
  if (std::strstr(expr, "heap allocation") != nullptr) {
    eigen_malloc_count().fetch_add(1);
    // To find the allocation: run the test under gdb with this set.
    if (std::getenv("ADASTAB_ABORT_ON_EIGEN_MALLOC") != nullptr) std::abort();
    return;
  }
  if (scope_depth().load() > 0) {
    eigen_assert_failures().fetch_add(1);
    return;
  }
  std::fprintf(stderr, "%s:%d: Eigen assertion failed: %s\n", file, line, expr);
  std::abort();
}
}  // namespace adastab::test

#if !defined(EIGEN_RUNTIME_NO_MALLOC)
#if defined(EIGEN_CORE_H) || defined(EIGEN_CORE_MODULE_H)
#error "include support/allocation_counter.hpp before any Eigen or adastab header"
#endif
#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x)                                                  \
  do {                                                                   \
    if (!(x)) ::adastab::test::eigen_assertion_failed(#x, __FILE__, __LINE__); \
  } while (false)
#define ADASTAB_TEST_COUNTS_EIGEN_MALLOC 1
#endif

#include <Eigen/Core>

namespace adastab::test {
/// Heap allocations (operator new and, when this header enabled it, Eigen's
/// malloc) made while this object lives.
class AllocationScope {
 public:
  AllocationScope()
      : start_(allocation_count().load()), eigen_start_(eigen_malloc_count().load()),
        asserts_start_(eigen_assert_failures().load()) {
    scope_depth().fetch_add(1);
    // set_is_malloc_allowed returns the new value, not the old one.
    previous_ = Eigen::internal::is_malloc_allowed();
    Eigen::internal::set_is_malloc_allowed(false);
  }
  ~AllocationScope() {
    Eigen::internal::set_is_malloc_allowed(previous_);
    scope_depth().fetch_sub(1);
  }
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;

  long long allocations() const {
    return (allocation_count().load() - start_) + (eigen_malloc_count().load() - eigen_start_);
  }
  /// Failed Eigen assertions other than the allocation check (should be 0).
  long long eigen_assertion_failures() const { return eigen_assert_failures().load() - asserts_start_; }

 private:
  long long start_, eigen_start_, asserts_start_;
  bool previous_ = true;
};
}  // namespace adastab::test

void* operator new(std::size_t size) {
  adastab::test::allocation_count().fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  adastab::test::allocation_count().fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
