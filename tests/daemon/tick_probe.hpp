#pragma once
// Test instruments for "the control tick allocates nothing and makes no syscalls but the bus
// ones":
//  * AllocProbe: the test binary replaces global operator new/delete; allocations are counted
//    only on a thread that armed the probe.
//  * SyscallProbe: a seccomp filter on the probed thread sends each of its syscalls to a
//    supervisor thread (SECCOMP_RET_USER_NOTIF), which records the number while armed and lets
//    the call continue (SECCOMP_USER_NOTIF_FLAG_CONTINUE). Install it on a thread that only
//    runs ticks; the filter stays with the thread until it exits.
#include <array>
#include <atomic>
#include <cstdint>
#include <set>
#include <string>
#include <thread>

namespace stickslip::testing {

struct AllocProbe {
  static void arm() noexcept;
  static void disarm() noexcept;
  static uint64_t count() noexcept;  // allocations on this thread while armed
};

class SyscallProbe {
 public:
  // Starts the supervisor thread (call on a thread other than the one to watch).
  SyscallProbe();
  ~SyscallProbe();
  // On the thread to watch. False (with why()) where seccomp user notification is unavailable.
  bool install_on_this_thread();
  void arm() noexcept { armed_.store(true, std::memory_order_seq_cst); }
  void disarm() noexcept { armed_.store(false, std::memory_order_seq_cst); }
  // Syscall numbers seen while armed, with counts.
  std::set<long> seen() const;
  uint64_t count(long nr) const { return counts_[static_cast<std::size_t>(nr) % counts_.size()].load(); }
  const std::string& why() const { return why_; }
  static std::string name(long nr);

 private:
  void supervise();
  std::atomic<int> fd_{-1};
  std::string why_;
  std::atomic<bool> armed_{false}, stop_{false};
  std::array<std::atomic<uint64_t>, 512> counts_{};
  std::thread sup_;
};

}  // namespace stickslip::testing
