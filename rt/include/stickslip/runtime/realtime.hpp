#pragma once
// Optional real-time setup of the calling thread: SCHED_FIFO priority, CPU affinity, locked
// memory. Each step that is not permitted (no CAP_SYS_NICE / CAP_IPC_LOCK, RLIMIT_RTPRIO 0,
// a CPU outside the allowed set) is reported as a warning and skipped, never fatal.
#include <cstddef>
#include <string>
#include <vector>

namespace stickslip::runtime {

struct RealtimeOptions {
  int fifo_priority = 0;   // 1..99; 0 keeps SCHED_OTHER
  int cpu = -1;            // pin to this CPU; -1 leaves affinity alone
  bool lock_memory = false;  // mlockall(MCL_CURRENT | MCL_FUTURE)
  std::size_t prefault_stack = 256 * 1024;  // bytes of stack touched up front (with lock_memory)
};

struct RealtimeReport {
  bool fifo = false, pinned = false, locked = false;
  std::vector<std::string> warnings;
};

RealtimeReport apply_realtime(const RealtimeOptions& opt);

}  // namespace stickslip::runtime
