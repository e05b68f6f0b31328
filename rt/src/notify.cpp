#include "stickslip/runtime/notify.hpp"
#include "stickslip/runtime/periodic_thread.hpp"

#include <systemd/sd-daemon.h>

#include <chrono>
#include <cstdlib>

#include "stickslip/runtime/clock.hpp"

namespace stickslip::runtime {

HealthNotifier::HealthNotifier(int64_t max_tick_age_ns) : max_age_(max_tick_age_ns) {
  const char* sock = std::getenv("NOTIFY_SOCKET");
  enabled_ = sock != nullptr && *sock != '\0';
  uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) watchdog_ns_ = static_cast<int64_t>(usec) * kNsPerUs;
}

HealthNotifier::~HealthNotifier() { stop(); }

void HealthNotifier::start() {
  if (!enabled_ || thread_.joinable()) return;
  stop_.store(false);
  thread_ = std::thread([this] {
    use_normal_scheduling();  // inherited SCHED_FIFO is for the control path only
    run();
  });
}

void HealthNotifier::stop() {
  if (!thread_.joinable()) return;
  stop_.store(true);
  thread_.join();
  sd_notify(0, "STOPPING=1");
}

void HealthNotifier::status(const char* text) {
  if (!enabled_) return;
  sd_notifyf(0, "STATUS=%s", text);
}

void HealthNotifier::run() {
  // Ping at half the watchdog interval; check health at least every 10 ms so READY=1 goes out
  // promptly after the first healthy tick.
  const int64_t ping_every = watchdog_ns_ > 0 ? watchdog_ns_ / 2 : 0;
  int64_t next_ping = 0;
  while (!stop_.load(std::memory_order_acquire)) {
    const int64_t now = now_ns();
    const int64_t last = last_ok_.load(std::memory_order_acquire);
    const bool healthy = last > 0 && now - last <= max_age_;
    if (healthy && !ready_.load(std::memory_order_relaxed)) {
      sd_notify(0, "READY=1");
      ready_.store(true, std::memory_order_relaxed);
    }
    if (healthy && ping_every > 0 && now >= next_ping) {
      sd_notify(0, "WATCHDOG=1");
      pings_.fetch_add(1, std::memory_order_relaxed);
      next_ping = now + ping_every;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

}  // namespace stickslip::runtime
