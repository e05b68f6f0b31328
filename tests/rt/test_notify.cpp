// HealthNotifier against a fake systemd notify socket: READY=1 only after the first healthy tick,
// WATCHDOG=1 at half WATCHDOG_USEC while ticks are healthy, and no pings once the loop stalls.
#include <catch2/catch.hpp>

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "stickslip/runtime/clock.hpp"
#include "stickslip/runtime/notify.hpp"

using namespace stickslip::runtime;

namespace {
std::vector<std::string> drain(int fd, int ms) {
  std::vector<std::string> out;
  const int64_t until = now_ns() + int64_t{ms} * kNsPerMs;
  while (now_ns() < until) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 5) <= 0) continue;
    char buf[512];
    const ssize_t n = recv(fd, buf, sizeof buf, 0);
    if (n > 0) out.emplace_back(buf, static_cast<std::size_t>(n));
  }
  return out;
}
int count(const std::vector<std::string>& v, const std::string& what) {
  int n = 0;
  for (const auto& s : v)
    if (s.find(what) != std::string::npos) ++n;
  return n;
}
}  // namespace

TEST_CASE("sd_notify: READY and WATCHDOG only from a healthy loop", "[runtime][notify]") {
  const std::string path = "/tmp/stickslip-notify-test-" + std::to_string(getpid());
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  REQUIRE(fd >= 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path.c_str());
  unlink(path.c_str());
  REQUIRE(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
  setenv("NOTIFY_SOCKET", path.c_str(), 1);
  setenv("WATCHDOG_USEC", "200000", 1);  // 200 ms: pings every 100 ms
  setenv("WATCHDOG_PID", std::to_string(getpid()).c_str(), 1);
  {
    HealthNotifier n(60 * kNsPerMs);
    CHECK(n.under_systemd());
    CHECK(n.watchdog_interval_ns() == 200 * kNsPerMs);
    n.start();
    // No tick yet: nothing is sent.
    auto msgs = drain(fd, 150);
    CHECK(count(msgs, "READY=1") == 0);
    CHECK(count(msgs, "WATCHDOG=1") == 0);
    // Healthy ticks every 20 ms for 500 ms: READY once, about 5 pings.
    std::thread loop([&] {
      for (int k = 0; k < 25; ++k) {
        n.healthy_tick(now_ns());
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
    msgs = drain(fd, 520);
    loop.join();
    CHECK(count(msgs, "READY=1") == 1);
    CHECK(count(msgs, "WATCHDOG=1") >= 3);
    CHECK(count(msgs, "WATCHDOG=1") <= 7);
    // The loop stalls: after the tick ages past 60 ms, no more pings.
    drain(fd, 100);
    msgs = drain(fd, 400);
    CHECK(count(msgs, "WATCHDOG=1") == 0);
    n.stop();
    msgs = drain(fd, 50);
    CHECK(count(msgs, "STOPPING=1") == 1);
  }
  unsetenv("NOTIFY_SOCKET");
  unsetenv("WATCHDOG_USEC");
  unsetenv("WATCHDOG_PID");
  close(fd);
  unlink(path.c_str());
}
