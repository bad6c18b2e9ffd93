// Counts every heap allocation of the test process, so that a test can prove
// that a hot path allocates nothing -- inside the compiled library as well as
// in the test's own translation unit.
//
// How: tests/support/allocation_counter.cpp, linked into every test
// executable, defines the C allocator (malloc, calloc, realloc, free,
// posix_memalign, aligned_alloc, memalign, valloc, pvalloc) and forwards to
// glibc's __libc_* implementations. A definition in the executable takes
// precedence over libc's for the whole process (the dynamic linker resolves
// the library's and libstdc++'s calls to it), so it sees
//   * Eigen's dense storage (std::malloc / aligned allocation),
//   * every operator new / new[] variant (plain, nothrow, aligned): libstdc++
//     implements them on malloc and aligned_alloc,
//   * SuiteSparse's, SUNDIALS' and NLopt's allocations.
// No macro, no eigen_assert redefinition: the code under test is compiled
// exactly as a user compiles it.
//
// Under AddressSanitizer (the dev preset) the sanitizer owns the allocator;
// the counter is then unavailable and AllocationScope::available() is false
// (the allocation tests skip themselves with GTEST_SKIP).
#pragma once

#include <cstdint>

namespace adastab::test {

/// Allocations (malloc family, hence every operator new) made by any thread
/// since the process started.
std::int64_t allocation_count() noexcept;
/// True when the counter is active in this executable.
bool allocation_counting_available() noexcept;

/// Heap allocations made while this object lives.
class AllocationScope {
 public:
  AllocationScope() noexcept : start_(allocation_count()) {}
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;
  /// Allocations since construction.
  long long allocations() const noexcept { return static_cast<long long>(allocation_count() - start_); }
  static bool available() noexcept { return allocation_counting_available(); }

 private:
  std::int64_t start_;
};

}  // namespace adastab::test

/// Skips the current test when the counter is not active (sanitizer builds).
#define ADASTAB_REQUIRE_ALLOCATION_COUNTER()                                        \
  do {                                                                              \
    if (!::adastab::test::AllocationScope::available())                             \
      GTEST_SKIP() << "allocation counter unavailable (sanitizer build)";           \
  } while (false)
