// The solve arena and its registry (solve_arena.hpp). The heap hook is in heap_hook.cpp.
#include "stickslip/runtime/solve_arena.hpp"

#include <cstdlib>
#include <cstring>
#include <new>

namespace stickslip {

namespace {
constexpr std::size_t kHeader = 16;  // keeps malloc's 16-byte alignment and the request size
constexpr int kMaxArenas = 64;

// The arenas' blocks, for free() from any thread. Registration happens at construction (not on
// the real-time path); free() scans the slots in use, a handful. A slot holds the block's range
// and its live count itself, so free() touches no arena object, and an arena destroyed with
// blocks still live leaves its slot retired, its block leaked and still recognised: a late
// free() of such a block is a count-down, never a glibc free of memory glibc did not hand out.
enum SlotState : int { kFree = 0, kInUse = 1, kRetired = 2 };
struct Slot {
  std::atomic<std::uintptr_t> begin{0}, end{0};
  std::atomic<std::size_t> live{0};
  std::atomic<int> state{kFree};
  std::atomic<SolveArena*> arena{nullptr};  // for totals(); null once destroyed
};
Slot g_slots[kMaxArenas];
std::atomic<int> g_used{0};  // slots ever used

thread_local SolveArena* t_current = nullptr;
}  // namespace

// Weak: heap_hook.cpp, when linked, overrides both.
__attribute__((weak)) bool heap::detail::hook_linked() noexcept { return false; }
__attribute__((weak)) std::uint64_t heap::detail::hook_system_allocations() noexcept { return 0; }

SolveArena::SolveArena(std::size_t bytes) : size_((bytes + 63) & ~std::size_t{63}) {
  // Taken from the system heap outside any scope (std::malloc goes through the hook, which
  // sends it to libc since no arena is open here, or is open but not this one's).
  SolveArena* prev = t_current;
  t_current = nullptr;
  base_ = static_cast<unsigned char*>(std::aligned_alloc(64, size_ ? size_ : 64));  // size_: a multiple of 64
  t_current = prev;
  if (!base_) throw std::bad_alloc();
  std::memset(base_, 0, size_);  // touch the pages now, not inside a solve
  for (int i = 0; i < kMaxArenas; ++i) {
    Slot& sl = g_slots[i];
    int expected = kFree;
    if (sl.state.compare_exchange_strong(expected, kInUse)) {
      slot_ = &sl;
      sl.live.store(0, std::memory_order_relaxed);
      sl.arena.store(this, std::memory_order_release);
      sl.begin.store(reinterpret_cast<std::uintptr_t>(base_), std::memory_order_release);
      sl.end.store(reinterpret_cast<std::uintptr_t>(base_) + size_, std::memory_order_release);  // after begin
      int u = g_used.load();
      while (u < i + 1 && !g_used.compare_exchange_weak(u, i + 1)) {
      }
      return;
    }
  }
  std::free(base_);
  throw std::bad_alloc();  // more than kMaxArenas live: one per NMPC is the design
}

SolveArena::~SolveArena() {
  Slot& sl = *static_cast<Slot*>(slot_);
  sl.arena.store(nullptr, std::memory_order_release);
  if (sl.live.load(std::memory_order_acquire) != 0) {
    sl.state.store(kRetired, std::memory_order_release);  // block and range kept for good
    return;
  }
  // Only end is cleared (begin stays until the slot is reused): a reader that still sees
  // the old end then also sees the old begin (and re-checks end, see slot_of()).
  sl.end.store(0, std::memory_order_release);
  sl.state.store(kFree, std::memory_order_release);
  std::free(base_);
}

void* SolveArena::take(std::size_t n, std::size_t align) noexcept {
  if (align < kHeader) align = kHeader;
  // (align is a power of two: the hook checks. Sizes are bounded before any sum: no overflow.)
  if (n > size_ || align > size_) {
    fallbacks_.fetch_add(1, std::memory_order_relaxed);
    return nullptr;
  }
  const std::uintptr_t b = reinterpret_cast<std::uintptr_t>(base_);
  const std::uintptr_t p = (b + used_ + kHeader + align - 1) & ~(std::uintptr_t{align} - 1);
  const std::size_t end = static_cast<std::size_t>(p - b) + n;
  if (end > size_) {
    fallbacks_.fetch_add(1, std::memory_order_relaxed);
    return nullptr;
  }
  std::memcpy(reinterpret_cast<void*>(p - kHeader), &n, sizeof n);
  used_ = end;
  if (used_ > high_) high_ = used_;
  static_cast<Slot*>(slot_)->live.fetch_add(1, std::memory_order_relaxed);
  served_.fetch_add(1, std::memory_order_relaxed);
  return reinterpret_cast<void*>(p);
}

std::size_t SolveArena::live() const noexcept {
  return static_cast<const Slot*>(slot_)->live.load(std::memory_order_acquire);
}

std::size_t SolveArena::size_of(const void* p) noexcept {
  std::size_t n;
  std::memcpy(&n, static_cast<const unsigned char*>(p) - kHeader, sizeof n);
  return n;
}

// The block rewinds when the outermost scope opens or closes with nothing live. (A block that
// stays live, e.g. a buffer some library allocated lazily inside a scope, stops the rewinds:
// later requests then fall back to the system heap, counted in fallbacks().)
ArenaScope::ArenaScope(SolveArena& a) noexcept : a_(a), prev_(t_current) {
  if (a_.depth_++ == 0 && a_.live() == 0) a_.used_ = 0;
  t_current = &a_;
}

ArenaScope::~ArenaScope() {
  t_current = prev_;
  if (--a_.depth_ == 0 && a_.live() == 0) a_.used_ = 0;
}

namespace heap {
SolveArena* current() noexcept { return t_current; }
namespace {
// The slot whose block holds p. end is read first (registration stores begin before end, so a
// new end implies the new begin) and again after begin: a slot freed and reused between the
// two reads changes end, and the pair is read again.
Slot* slot_of(const void* p) noexcept {
  const auto q = reinterpret_cast<std::uintptr_t>(p);
  const int n = g_used.load(std::memory_order_acquire);
  for (int i = 0; i < n; ++i) {
    Slot& sl = g_slots[i];
    for (;;) {
      const std::uintptr_t end = sl.end.load(std::memory_order_acquire);
      if (q >= end) break;
      const std::uintptr_t begin = sl.begin.load(std::memory_order_acquire);
      if (sl.end.load(std::memory_order_acquire) != end) continue;
      if (q >= begin) return &sl;
      break;
    }
  }
  return nullptr;
}
}  // namespace

bool owned(const void* p) noexcept { return slot_of(p) != nullptr; }
bool release(void* p) noexcept {
  Slot* sl = slot_of(p);
  if (!sl) return false;
  sl->live.fetch_sub(1, std::memory_order_acq_rel);
  return true;
}
Totals totals() noexcept {
  Totals t;
  const int n = g_used.load(std::memory_order_acquire);
  for (int i = 0; i < n; ++i)
    if (const SolveArena* a = g_slots[i].arena.load(std::memory_order_acquire)) {
      t.served += a->served();
      t.fallbacks += a->fallbacks();
      ++t.arenas;
    }
  return t;
}
bool hooked() noexcept { return detail::hook_linked(); }
std::uint64_t system_allocations_on_this_thread() noexcept {
  return detail::hook_system_allocations();
}
}  // namespace heap

}  // namespace stickslip
