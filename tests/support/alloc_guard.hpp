#pragma once
// Fails a test if guarded code allocates (Drake's LimitMalloc idea). Link stickslip_alloc_guard,
// which replaces the global operator new/delete with counting versions for the whole test binary.
#include <cstddef>

namespace stickslip::test {

// Counts heap allocations made on this thread while alive.
class AllocGuard {
 public:
  AllocGuard();
  ~AllocGuard();
  std::size_t count() const;
};

std::size_t allocations_on_this_thread();

}  // namespace stickslip::test
