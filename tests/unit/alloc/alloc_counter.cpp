#include "tests/unit/alloc/alloc_counter.hpp"

#include <atomic>
#include <cstddef>

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);
}

namespace {
std::atomic<bool> g_armed{false};
std::atomic<uint64_t> g_allocs{0};
std::atomic<uint64_t> g_frees{0};
inline void CountAlloc() {
  if (g_armed.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

namespace alloc_counter {
void Arm() { g_armed = true; }
void Disarm() { g_armed = false; }
uint64_t Allocations() { return g_allocs; }
uint64_t Frees() { return g_frees; }
void ResetCounts() {
  g_allocs = 0;
  g_frees = 0;
}
}  // namespace alloc_counter

extern "C" {
void* malloc(size_t n) {
  CountAlloc();
  return __libc_malloc(n);
}
void* calloc(size_t a, size_t b) {
  CountAlloc();
  return __libc_calloc(a, b);
}
void* realloc(void* p, size_t n) {
  CountAlloc();
  return __libc_realloc(p, n);
}
void* memalign(size_t a, size_t n) {
  CountAlloc();
  return __libc_memalign(a, n);
}
void* aligned_alloc(size_t a, size_t n) {
  CountAlloc();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, size_t a, size_t n) {
  CountAlloc();
  *out = __libc_memalign(a, n);
  return *out == nullptr ? 12 /* ENOMEM */ : 0;
}
void free(void* p) {
  if (p != nullptr && g_armed.load(std::memory_order_relaxed)) g_frees.fetch_add(1);
  __libc_free(p);
}
}
