#include "stickslip/runtime/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace stickslip::runtime {

namespace {
[[gnu::noinline]] void touch_stack(std::size_t bytes) {
  volatile char buf[4096];
  for (std::size_t i = 0; i < sizeof buf; i += 64) buf[i] = 0;
  if (bytes > sizeof buf) touch_stack(bytes - sizeof buf);
}
std::string err(const char* what, int e) { return std::string(what) + ": " + std::strerror(e); }
}  // namespace

RealtimeReport apply_realtime(const RealtimeOptions& opt) {
  RealtimeReport r;
  if (opt.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.locked = true;
      touch_stack(opt.prefault_stack);
    } else {
      r.warnings.push_back(err("mlockall not permitted, memory stays pageable (needs CAP_IPC_LOCK)",
                               errno));
    }
  }
  if (opt.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (opt.cpu >= CPU_SETSIZE) {
      r.warnings.push_back("cpu " + std::to_string(opt.cpu) + " out of range, affinity unchanged");
    } else {
      CPU_SET(opt.cpu, &set);
      const int e = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
      if (e == 0)
        r.pinned = true;
      else
        r.warnings.push_back(err(("cannot pin to cpu " + std::to_string(opt.cpu)).c_str(), e));
    }
  }
  if (opt.fifo_priority > 0) {
    sched_param sp{};
    sp.sched_priority = opt.fifo_priority;
    const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (e == 0)
      r.fifo = true;
    else
      r.warnings.push_back(err(("SCHED_FIFO " + std::to_string(opt.fifo_priority) +
                                " not permitted, staying SCHED_OTHER (needs CAP_SYS_NICE)")
                                   .c_str(),
                               e));
  }
  return r;
}

}  // namespace stickslip::runtime
