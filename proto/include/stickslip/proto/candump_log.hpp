#pragma once
// Bus logs in candump's -L format, "(1436509052.249713) vcan0 123#DEADBEEF", which canplayer
// replays. The writer's log() is real-time safe (formats into a preallocated lock-free ring);
// the file I/O happens in drain(), called from a non-real-time thread (LogFlusher) or at the end.
#include <linux/can.h>
#include <net/if.h>

#include <atomic>
#include <cstdint>
#include <fstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "stickslip/runtime/periodic_thread.hpp"

namespace stickslip::proto {

// Single producer (log) and single consumer (drain) may run on different threads.
class CandumpLogWriter {
 public:
  explicit CandumpLogWriter(std::string ifname, std::size_t capacity_bytes = 1u << 20);
  // Appends one line; false (and counted in dropped()) if the ring is full. Never blocks.
  bool log(const can_frame& f, uint64_t realtime_ns) noexcept;
  // Writes everything logged so far to fd; returns false on a write error.
  bool drain(int fd);
  // Moves everything logged so far into out (tests, small tools).
  void drain(std::string& out);
  uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  uint64_t logged() const noexcept { return logged_.load(std::memory_order_relaxed); }

 private:
  template <class Sink>
  bool drain_with(Sink&& sink);
  std::string ifname_;
  std::vector<char> ring_;
  std::atomic<std::size_t> head_{0};  // total bytes produced
  std::atomic<std::size_t> tail_{0};  // total bytes consumed
  std::atomic<uint64_t> dropped_{0};
  std::atomic<uint64_t> logged_{0};
};

// Formats one log line (with '\n') into buf; returns its length. Exposed for tests.
std::size_t format_candump_line(const can_frame& f, uint64_t realtime_ns, std::string_view ifname,
                                char* buf, std::size_t size) noexcept;

// Drains a writer into a file every period on its own thread, and once more on destruction.
class LogFlusher {
 public:
  // Throws stickslip::InputError naming the path if it cannot be opened.
  LogFlusher(CandumpLogWriter& writer, const std::string& path, int period_ms = 100);
  ~LogFlusher();
  LogFlusher(const LogFlusher&) = delete;
  LogFlusher& operator=(const LogFlusher&) = delete;

 private:
  CandumpLogWriter& writer_;
  int fd_;
  runtime::PeriodicThread thread_;  // last member: stopped (final drain) before fd_ closes
};

struct LogRecord {
  uint64_t timestamp_ns = 0;
  char ifname[IFNAMSIZ] = {};
  can_frame frame{};
};

// Parses one line; nullptr on success, else what is wrong. Accepts id#data (3-digit standard,
// 8-digit extended or error-frame ids), '.' between data bytes, and remote frames id#R[len].
// CAN FD lines (id##...) are rejected: the rig bus is classic CAN.
const char* parse_candump_line(std::string_view line, LogRecord& rec) noexcept;

class CandumpLogReader {
 public:
  // Throws stickslip::InputError naming the path if it cannot be opened.
  explicit CandumpLogReader(const std::string& path);
  // Next record; false at the end. Blank lines are skipped. Throws stickslip::InputError
  // "<path>:<line>" with the reason on a malformed line.
  bool next(LogRecord& rec);
  std::size_t line_number() const noexcept { return line_no_; }

 private:
  std::string path_;
  std::ifstream in_;
  std::string line_;
  std::size_t line_no_ = 0;
};

}  // namespace stickslip::proto
