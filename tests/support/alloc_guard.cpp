#include "alloc_guard.hpp"

#include <cstdlib>
#include <new>

#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define STICKSLIP_INTERPOSE_MALLOC 1
#else
#define STICKSLIP_INTERPOSE_MALLOC 0
#endif

namespace {
thread_local std::size_t g_count = 0;
thread_local int g_armed = 0;
void* counted(std::size_t n) {
  if (!STICKSLIP_INTERPOSE_MALLOC && g_armed > 0) ++g_count;  // else malloc counts it
  void* p = std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  return p;
}
void* counted_aligned(std::size_t n, std::align_val_t a) {
  if (g_armed > 0) ++g_count;
  void* p = std::aligned_alloc(static_cast<std::size_t>(a),
                               (n + static_cast<std::size_t>(a) - 1) & ~(static_cast<std::size_t>(a) - 1));
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

// C allocations too (CVODE, NLopt are C): glibc's malloc is interposed by defining it here.
// Sanitizers interpose malloc themselves, so there only operator new is counted.
#if STICKSLIP_INTERPOSE_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  if (g_armed > 0) ++g_count;
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  if (g_armed > 0) ++g_count;
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  if (g_armed > 0) ++g_count;
  return __libc_realloc(p, n);
}
}
#endif

void* operator new(std::size_t n) { return counted(n); }
void* operator new[](std::size_t n) { return counted(n); }
void* operator new(std::size_t n, std::align_val_t a) { return counted_aligned(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted_aligned(n, a); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted(n);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }

namespace stickslip::test {
AllocGuard::AllocGuard() {
  g_count = 0;
  ++g_armed;
}
AllocGuard::~AllocGuard() { --g_armed; }
std::size_t AllocGuard::count() const { return g_count; }
std::size_t allocations_on_this_thread() { return g_count; }
}  // namespace stickslip::test
