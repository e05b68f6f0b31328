#pragma once
// The logging side of the control loop: a thread that drains the tick's telemetry queue into a
// CSV (one row per tick) and its event queue (mode transitions) to stderr, i.e. the journal
// under systemd. The control thread only pushes plain records.
#include <cstdio>
#include <string>

#include "stickslip/daemon/core.hpp"
#include "stickslip/daemon/telemetry_row.hpp"
#include "stickslip/runtime/periodic_thread.hpp"

namespace stickslip::daemon {

class TelemetryWriter {
 public:
  // path "" keeps no CSV (events are still printed). Throws InputError if it cannot open.
  // monotonic_clock: the ticks' `now` is CLOCK_MONOTONIC (real time), so each row also gets
  // its CLOCK_REALTIME `unix_time` (to line up with candump and other processes); else NaN.
  TelemetryWriter(CoreBase& core, const std::string& path, bool monotonic_clock = false);
  ~TelemetryWriter();
  void start();
  void stop();  // drains everything left
  uint64_t rows() const { return rows_; }

 private:
  void drain();
  void write_row(const TelemetryRow& r);
  CoreBase& core_;
  std::FILE* f_ = nullptr;
  uint64_t rows_ = 0;
  bool monotonic_clock_ = false;
  double unix_offset_s_ = 0;  // CLOCK_REALTIME - CLOCK_MONOTONIC at start
  runtime::PeriodicThread th_;
};

}  // namespace stickslip::daemon
