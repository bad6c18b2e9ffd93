// Counts global heap allocations so that a test can prove a hot path
// allocates nothing. Include in exactly ONE translation unit of a test
// executable: it replaces the global operator new/delete.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace adastab::test {
inline std::atomic<long long>& allocation_count() {
  static std::atomic<long long> count{0};
  return count;
}
/// Allocations made while this object lives.
class AllocationScope {
 public:
  AllocationScope() : start_(allocation_count().load()) {}
  long long allocations() const { return allocation_count().load() - start_; }

 private:
  long long start_;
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
