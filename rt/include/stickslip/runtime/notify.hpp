#pragma once
// systemd readiness and watchdog (sd_notify). The control thread only stores the time of its
// last healthy tick in an atomic; a separate thread sends READY=1 after the first healthy tick
// and WATCHDOG=1 every half WATCHDOG_USEC while the last healthy tick is recent. A stalled or
// overrunning loop therefore stops the pings and systemd restarts the service; the control
// thread itself never makes the notify syscalls. Outside systemd (no NOTIFY_SOCKET) it is
// inert.
#include <atomic>
#include <cstdint>
#include <thread>

namespace stickslip::runtime {

class HealthNotifier {
 public:
  // A tick older than max_tick_age_ns is not healthy.
  explicit HealthNotifier(int64_t max_tick_age_ns);
  ~HealthNotifier();
  HealthNotifier(const HealthNotifier&) = delete;
  HealthNotifier& operator=(const HealthNotifier&) = delete;

  void start();
  // Sends STOPPING=1 and stops the thread.
  void stop();

  // Control thread, end of a tick that ran on time and in a mode that is not stuck.
  void healthy_tick(int64_t now_ns) noexcept { last_ok_.store(now_ns, std::memory_order_release); }

  bool under_systemd() const noexcept { return enabled_; }
  int64_t watchdog_interval_ns() const noexcept { return watchdog_ns_; }  // 0: no watchdog
  uint64_t pings() const noexcept { return pings_.load(std::memory_order_relaxed); }
  bool ready_sent() const noexcept { return ready_.load(std::memory_order_relaxed); }
  // Status line shown by `systemctl status` (allocates; not for the control thread).
  void status(const char* text);

 private:
  void run();
  int64_t max_age_;
  bool enabled_ = false;
  int64_t watchdog_ns_ = 0;
  std::atomic<int64_t> last_ok_{0};
  std::atomic<bool> stop_{false};
  std::atomic<bool> ready_{false};
  std::atomic<uint64_t> pings_{0};
  std::thread thread_;
};

}  // namespace stickslip::runtime
