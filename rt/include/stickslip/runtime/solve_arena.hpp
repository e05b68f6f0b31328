#pragma once
// A fixed block, allocated once, that serves the C heap requests of code we do not own while
// an ArenaScope is open on the calling thread. NLopt 2.7.1's SLSQP mallocs its work arrays in
// every nlopt_optimize; inside the NMPC's scope those requests come from its arena instead,
// so a solve takes nothing from the system heap (no lock, no brk/mmap) and the whole NMPC step
// is allocation-free (tests/control/test_allocation.cpp).
//
// It needs the heap hook (heap_hook.cpp, the `stickslip_heap_hook` object library) linked into
// the executable: that file defines malloc, calloc, realloc, free and the aligned variants, and
// asks this arena first. Without the hook (sanitizer builds, which interpose malloc
// themselves) every request goes to the system heap as before and served() stays 0.
//
// Allocation is a bump pointer with a 16-byte header; free() only counts down, and the block
// rewinds when the last scope closes with nothing live. A request that does not fit goes to the
// system heap and is counted (fallbacks()): behaviour stays correct, the count says the arena
// is too small. Memory from an arena may be freed from any thread, after its scope, by free();
// an arena destroyed while some of its memory is live keeps (leaks) its block so that such a
// late free() stays harmless.
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace stickslip {

class SolveArena {
 public:
  explicit SolveArena(std::size_t bytes);
  ~SolveArena();
  SolveArena(const SolveArena&) = delete;
  SolveArena& operator=(const SolveArena&) = delete;

  std::size_t capacity() const noexcept { return size_; }
  std::uint64_t served() const noexcept { return served_.load(std::memory_order_relaxed); }
  std::uint64_t fallbacks() const noexcept { return fallbacks_.load(std::memory_order_relaxed); }
  std::size_t high_water() const noexcept { return high_; }
  std::size_t live() const noexcept;  // requests served and not yet freed

  // For the heap hook. take(): nullptr (and a fallback counted) when it does not fit.
  void* take(std::size_t n, std::size_t align) noexcept;
  bool owns(const void* p) const noexcept { return p >= base_ && p < base_ + size_; }
  static std::size_t size_of(const void* p) noexcept;  // the request size behind p

 private:
  friend class ArenaScope;
  unsigned char* base_ = nullptr;
  std::size_t size_ = 0, used_ = 0, high_ = 0;
  int depth_ = 0;
  void* slot_ = nullptr;  // its registry slot (solve_arena.cpp), which also counts live blocks
  std::atomic<std::uint64_t> served_{0}, fallbacks_{0};
};

// Routes this thread's C heap requests to `a` while alive. Nestable; one thread at a time.
class ArenaScope {
 public:
  explicit ArenaScope(SolveArena& a) noexcept;
  ~ArenaScope();
  ArenaScope(const ArenaScope&) = delete;
  ArenaScope& operator=(const ArenaScope&) = delete;

 private:
  SolveArena& a_;
  SolveArena* prev_;
};

namespace heap {
// The arena open on this thread, or nullptr.
SolveArena* current() noexcept;
// Whether p lies in an arena's block (any thread's, live or retired; a short scan of the
// registry), and free()'s part: count p's block down; false if p is not arena memory.
bool owned(const void* p) noexcept;
bool release(void* p) noexcept;
// Summed over the live arenas (what a daemon reports at exit).
struct Totals {
  std::uint64_t served = 0, fallbacks = 0;
  int arenas = 0;
};
Totals totals() noexcept;
// True when the heap hook is linked into this executable (a tool like valgrind may still
// replace its malloc: then served stays 0).
bool hooked() noexcept;
// Requests this thread sent to the system heap through the hook (0 without it): what the
// tests' allocation guard counts.
std::uint64_t system_allocations_on_this_thread() noexcept;

namespace detail {  // weak defaults in solve_arena.cpp; heap_hook.cpp defines the real ones
bool hook_linked() noexcept;
std::uint64_t hook_system_allocations() noexcept;
}  // namespace detail
}  // namespace heap

}  // namespace stickslip
