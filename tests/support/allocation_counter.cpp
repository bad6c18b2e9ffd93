// The process-wide allocation counter of support/allocation_counter.hpp: the C
// allocator interposed in the test executable, forwarding to glibc.
#include "support/allocation_counter.hpp"

#include <atomic>
#include <cerrno>
#include <cstddef>

#if defined(__SANITIZE_ADDRESS__)
#define ADASTAB_ALLOCATION_COUNTER_ACTIVE 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ADASTAB_ALLOCATION_COUNTER_ACTIVE 0
#endif
#endif
#ifndef ADASTAB_ALLOCATION_COUNTER_ACTIVE
#if defined(__GLIBC__) || defined(__linux__)
#define ADASTAB_ALLOCATION_COUNTER_ACTIVE 1
#else
#define ADASTAB_ALLOCATION_COUNTER_ACTIVE 0
#endif
#endif

namespace {
// Constant-initialised: valid before any constructor runs (the loader and
// libstdc++ allocate before main).
std::atomic<std::int64_t> g_allocations{0};
}  // namespace

namespace adastab::test {
std::int64_t allocation_count() noexcept { return g_allocations.load(std::memory_order_relaxed); }
bool allocation_counting_available() noexcept { return ADASTAB_ALLOCATION_COUNTER_ACTIVE != 0; }
}  // namespace adastab::test

#if ADASTAB_ALLOCATION_COUNTER_ACTIVE
extern "C" {
// glibc's own entry points (exported by libc.so.6 for exactly this purpose).
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* __libc_memalign(std::size_t, std::size_t);
void* __libc_valloc(std::size_t);
void* __libc_pvalloc(std::size_t);

namespace {
inline void count() noexcept { g_allocations.fetch_add(1, std::memory_order_relaxed); }
}  // namespace

void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t k, std::size_t n) {
  count();
  return __libc_calloc(k, n);
}
void* realloc(void* p, std::size_t n) {
  count();  // a realloc may move: counted as an allocation, as it can be one
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t alignment, std::size_t n) {
  count();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  count();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) return EINVAL;
  count();
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr && n != 0) return ENOMEM;
  *out = p;
  return 0;
}
void* valloc(std::size_t n) {
  count();
  return __libc_valloc(n);
}
void* pvalloc(std::size_t n) {
  count();
  return __libc_pvalloc(n);
}
}  // extern "C"
#endif
