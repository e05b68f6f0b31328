#pragma once
// A background thread that calls fn() every `period` until stopped, then once more (final
// drain). The logging side of the real-time queues: the control thread pushes plain records
// into SpscQueues, this thread pops them and does the formatting and file I/O.
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <thread>

namespace stickslip::runtime {

// Helper threads (logging, notification) are created by a thread that may already run
// SCHED_FIFO (threads inherit it); they must never compete with the control path at that
// priority, so they drop back to normal scheduling first.
inline void use_normal_scheduling() noexcept {
  sched_param sp{};
  sp.sched_priority = 0;
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
  cpu_set_t all;  // off the control thread's CPU too (the kernel drops CPUs not allowed)
  CPU_ZERO(&all);
  for (int c = 0; c < CPU_SETSIZE && c < 1024; ++c) CPU_SET(c, &all);
  pthread_setaffinity_np(pthread_self(), sizeof all, &all);
}

class PeriodicThread {
 public:
  PeriodicThread() = default;
  ~PeriodicThread() { stop(); }
  PeriodicThread(const PeriodicThread&) = delete;
  PeriodicThread& operator=(const PeriodicThread&) = delete;

  void start(std::function<void()> fn, std::chrono::milliseconds period) {
    stop();
    stop_.store(false);
    thread_ = std::thread([this, f = std::move(fn), period] {
      use_normal_scheduling();
      while (!stop_.load(std::memory_order_acquire)) {
        f();
        std::this_thread::sleep_for(period);
      }
      f();
    });
  }
  void stop() {
    if (!thread_.joinable()) return;
    stop_.store(true, std::memory_order_release);
    thread_.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace stickslip::runtime
