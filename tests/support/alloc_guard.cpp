#include "alloc_guard.hpp"

#include <cstdint>
#include <cstdlib>
#include <new>

#include "stickslip/runtime/solve_arena.hpp"

// Counted: every operator new, and (with the heap hook, rt/src/heap_hook.cpp) every C
// allocation that reaches the system heap. operator new takes glibc's heap directly, never a
// solve arena, so C++ allocations inside an arena scope are still caught; only C requests an
// arena serves (NLopt's work arrays) are not heap allocations. Without the hook (sanitizer
// builds, whose runtimes interpose malloc) only operator new is counted.
#ifdef STICKSLIP_HEAP_HOOK
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
}
namespace {
void* raw_malloc(std::size_t n) { return __libc_malloc(n); }
void* raw_aligned(std::size_t a, std::size_t n) { return __libc_memalign(a, n); }
}  // namespace
#else
namespace {
void* raw_malloc(std::size_t n) { return std::malloc(n); }
void* raw_aligned(std::size_t a, std::size_t n) { return std::aligned_alloc(a, n); }
}  // namespace
#endif

namespace {
thread_local std::size_t g_count = 0;   // operator new calls while armed
thread_local std::uint64_t g_base = 0;  // the hook's count when the guard armed
thread_local int g_armed = 0;
void* counted(std::size_t n) {
  if (g_armed > 0) ++g_count;
  void* p = raw_malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  return p;
}
void* counted_aligned(std::size_t n, std::align_val_t a) {
  if (g_armed > 0) ++g_count;
  const auto al = static_cast<std::size_t>(a);
  void* p = raw_aligned(al, (n + al - 1) & ~(al - 1));
  if (!p) throw std::bad_alloc();
  return p;
}
std::size_t current_count() {
  return g_count +
         static_cast<std::size_t>(stickslip::heap::system_allocations_on_this_thread() - g_base);
}
}  // namespace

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
  g_base = stickslip::heap::system_allocations_on_this_thread();
  ++g_armed;
}
AllocGuard::~AllocGuard() { --g_armed; }
std::size_t AllocGuard::count() const { return current_count(); }
std::size_t allocations_on_this_thread() { return current_count(); }
}  // namespace stickslip::test
