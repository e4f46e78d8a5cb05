#include "tests/common/allocation_counter.h"

#include <cstddef>

#if defined(__SANITIZE_ADDRESS__)
#define SHOAL_COUNT_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SHOAL_COUNT_ALLOCATIONS 0
#endif
#endif
#ifndef SHOAL_COUNT_ALLOCATIONS
#define SHOAL_COUNT_ALLOCATIONS 1
#endif

namespace {
// Plain (initial-exec) thread-local storage: reading it never allocates.
__thread long g_allocations = 0;
__thread int g_counting = 0;
}  // namespace

#if SHOAL_COUNT_ALLOCATIONS
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* p);

void* malloc(std::size_t size) {
  if (g_counting) ++g_allocations;
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  if (g_counting) ++g_allocations;
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  if (g_counting) ++g_allocations;
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  if (g_counting) ++g_allocations;
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  if (g_counting) ++g_allocations;
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  if (g_counting) ++g_allocations;
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void free(void* p) { __libc_free(p); }
}
#endif

namespace shoal::testing {

bool AllocationCountingAvailable() { return SHOAL_COUNT_ALLOCATIONS != 0; }

AllocationCounter::AllocationCounter() : start_(g_allocations) { ++g_counting; }
AllocationCounter::~AllocationCounter() { --g_counting; }
long AllocationCounter::count() const { return g_allocations - start_; }

}  // namespace shoal::testing
