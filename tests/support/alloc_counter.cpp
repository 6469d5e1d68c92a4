#include "support/alloc_counter.hpp"

// Interposes the C allocator (glibc: the program's malloc wins over libc's and forwards to __libc_*), so every
// heap allocation is seen: operator new, Eigen's aligned_malloc and plain malloc alike.

#include <atomic>
#include <cerrno>
#include <cstddef>

#if defined(__has_feature)  // clang names the sanitizers so; gcc defines __SANITIZE_ADDRESS__
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define COOPMANIP_SANITIZED_ALLOCATOR
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__) || defined(COOPMANIP_SANITIZED_ALLOCATOR)
#define COOPMANIP_COUNT_ALLOCATIONS 0  // the sanitizer owns malloc: counting is off, the allocation tests skip
#else
#define COOPMANIP_COUNT_ALLOCATIONS 1
#endif

namespace {
std::atomic<std::size_t> g_allocations{0};
std::atomic<int> g_counting{0};

[[maybe_unused]] inline void note() {
  if (g_counting.load(std::memory_order_relaxed) > 0) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#if COOPMANIP_COUNT_ALLOCATIONS
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t size) {
  note();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  note();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  note();
  return __libc_realloc(p, size);
}
void* aligned_alloc(std::size_t align, std::size_t size) {
  note();
  return __libc_memalign(align, size);
}
void* memalign(std::size_t align, std::size_t size) {
  note();
  return __libc_memalign(align, size);
}
int posix_memalign(void** out, std::size_t align, std::size_t size) {
  note();
  void* p = __libc_memalign(align, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif

namespace coopmanip::test {

bool allocationCountingAvailable() { return COOPMANIP_COUNT_ALLOCATIONS != 0; }

AllocationCounter::AllocationCounter() : start_(g_allocations.load()) { g_counting.fetch_add(1); }
AllocationCounter::~AllocationCounter() { g_counting.fetch_sub(1); }
std::size_t AllocationCounter::count() const { return g_allocations.load() - start_; }

}  // namespace coopmanip::test
