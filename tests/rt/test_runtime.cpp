// stickslip_runtime: fixed-rate loop and SPSC queue (the supervisor on top of them:
// test_supervisor.cpp).
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <thread>
#include <vector>

#include "stickslip/runtime/fixed_rate.hpp"
#include "stickslip/runtime/histogram.hpp"
#include "stickslip/runtime/spsc_queue.hpp"

using namespace stickslip::runtime;

TEST_CASE("fixed-rate loop keeps its grid and measures lateness", "[runtime]") {
  const int64_t period = 2 * kNsPerMs;
  FixedRateLoop loop(period);
  const int64_t first = loop.next_due_ns();
  LatencyHistogram h;
  for (int i = 0; i < 100; ++i) {
    const Tick t = loop.wait_next();
    CHECK(t.due_ns == first + static_cast<int64_t>(t.index) * period);
    CHECK(t.lateness_ns >= 0);
    h.record(t.lateness_ns);
  }
  CHECK(h.count() == 100);
  // Generous bound for a shared CI machine; the measured figures are in docs/journal.md (the soaks).
  CHECK(h.percentile(50) < 5 * kNsPerMs);
}

TEST_CASE("fixed-rate loop skips, not bunches, ticks after an overrun", "[runtime]") {
  const int64_t period = 2 * kNsPerMs;
  FixedRateLoop loop(period);
  loop.wait_next();
  std::this_thread::sleep_for(std::chrono::milliseconds(9));  // ~4 periods of work
  const Tick t = loop.wait_next();
  CHECK(t.skipped >= 3);
  const Tick t2 = loop.wait_next();
  CHECK(t2.index == t.index + 1);
  CHECK(t2.skipped == 0);
}

TEST_CASE("fixed-rate loop: shift() moves the next due time and the grid after it", "[runtime][phase]") {
  const int64_t period = 2 * kNsPerMs;
  FixedRateLoop loop(period);
  const Tick t0 = loop.wait_next();
  loop.shift(300000);
  const Tick t1 = loop.wait_next();
  CHECK(t1.due_ns == t0.due_ns + period + 300000);
  CHECK(t1.lateness_ns >= 0);
  loop.shift(-300000);
  const Tick t2 = loop.wait_next();
  CHECK(t2.due_ns == t1.due_ns + period - 300000);
  CHECK(t2.index == t0.index + 2);
}

TEST_CASE("SPSC queue: order, full queue refused and counted, threads", "[runtime]") {
  SpscQueue<uint64_t, 8> q;
  for (uint64_t i = 0; i < 8; ++i) CHECK(q.try_push(i));
  CHECK_FALSE(q.try_push(99));
  CHECK(q.dropped() == 1);
  uint64_t v = 0;
  for (uint64_t i = 0; i < 8; ++i) {
    REQUIRE(q.try_pop(v));
    CHECK(v == i);
  }
  CHECK_FALSE(q.try_pop(v));

  auto big = std::make_unique<SpscQueue<uint64_t, 1024>>();
  const uint64_t n = 200000;
  std::thread prod([&] {
    for (uint64_t i = 0; i < n; ++i)
      while (!big->try_push(i)) std::this_thread::yield();
  });
  uint64_t expect = 0;
  bool in_order = true;
  while (expect < n) {
    uint64_t x;
    if (big->try_pop(x)) {
      in_order = in_order && x == expect;
      ++expect;
    }
  }
  prod.join();
  CHECK(in_order);
}

