// The heap hook: malloc and friends for the whole executable (glibc lets an executable
// interpose them). While a SolveArena's scope is open on the calling thread its requests are
// served from the arena; everything else goes to glibc's allocator unchanged. Linked as the
// object library `stickslip_heap_hook` into stickslipd, `stickslip` and the tests, not into
// sanitizer builds (they interpose malloc themselves; CMake leaves the hook out there).
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "stickslip/runtime/solve_arena.hpp"

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}

namespace {
thread_local std::uint64_t t_system = 0;  // requests sent to glibc from this thread

void* from_arena(std::size_t n, std::size_t align) {
  stickslip::SolveArena* a = stickslip::heap::current();
  return a ? a->take(n ? n : 1, align) : nullptr;
}
void* system_memalign(std::size_t align, std::size_t n) {
  ++t_system;
  return __libc_memalign(align, n);
}
}  // namespace

namespace stickslip::heap::detail {
bool hook_linked() noexcept { return true; }
std::uint64_t hook_system_allocations() noexcept { return t_system; }
}  // namespace stickslip::heap::detail

extern "C" {

void* malloc(std::size_t n) {
  if (void* p = from_arena(n, 16)) return p;
  ++t_system;
  return __libc_malloc(n);
}

void free(void* p) {
  if (!p) return;
  if (stickslip::heap::release(p)) return;
  __libc_free(p);
}

void* calloc(std::size_t k, std::size_t n) {
  if (n != 0 && k > SIZE_MAX / n) return nullptr;  // overflow: as glibc, no allocation
  if (void* p = from_arena(k * n, 16)) {
    std::memset(p, 0, k * n);
    return p;
  }
  ++t_system;
  return __libc_calloc(k, n);
}

void* realloc(void* p, std::size_t n) {
  if (!p) return malloc(n);
  if (stickslip::heap::owned(p)) {
    const std::size_t old = stickslip::SolveArena::size_of(p);
    if (n <= old) return p;
    void* q = malloc(n);
    if (!q) return nullptr;
    std::memcpy(q, p, old);
    stickslip::heap::release(p);
    return q;
  }
  ++t_system;
  return __libc_realloc(p, n);
}

void* aligned_alloc(std::size_t align, std::size_t n) {
  if (align == 0 || (align & (align - 1)) != 0) return system_memalign(align, n);  // glibc decides
  if (void* p = from_arena(n, align)) return p;
  return system_memalign(align, n);
}

void* memalign(std::size_t align, std::size_t n) { return aligned_alloc(align, n); }

int posix_memalign(void** out, std::size_t align, std::size_t n) {
  if (align < sizeof(void*) || (align & (align - 1)) != 0) return 22;  // EINVAL
  void* p = aligned_alloc(align, n);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}

}  // extern "C"
