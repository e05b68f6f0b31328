#pragma once
// SocketCAN CAN_RAW transport: kernel id filter, error frames, SO_TIMESTAMP receive times,
// non-blocking I/O. open()/close() are setup calls; send/recv/flush are real-time safe
// (no allocation, no exceptions, never block).
#include <linux/can.h>

#include <cstdint>
#include <span>
#include <string>

#include "stickslip/proto/bus_stats.hpp"
#include "stickslip/proto/tx_queue.hpp"

namespace stickslip::proto {

class CandumpLogWriter;

struct RxFrame {
  can_frame frame;
  uint64_t timestamp_ns;  // kernel receive time (CLOCK_REALTIME, from SO_TIMESTAMP)
};

enum class IoResult : uint8_t {
  Ok,          // sent / received a data frame
  Queued,      // send: kernel out of buffers, frame kept and retried by flush()
  WouldBlock,  // recv: nothing to read
  ErrorFrame,  // recv: an error frame; counted, state updated, frame returned for logging
  Error,       // errno-level failure (counted in io_errors); see last_errno()
};

struct OpenOptions {
  bool all_ids = false;         // no id filter (loggers, tests); else only the given ids
  bool receive_own = false;     // also receive frames this socket sent
  int rcvbuf_bytes = 0;         // SO_RCVBUF; 0 keeps the kernel default
};

// Counts an error frame and updates bus-off state (pure; used by CanSocket::recv).
void classify_error_frame(const can_frame& f, BusStats& stats, bool& bus_off) noexcept;

class CanSocket {
 public:
  CanSocket() = default;
  ~CanSocket();
  CanSocket(const CanSocket&) = delete;
  CanSocket& operator=(const CanSocket&) = delete;
  CanSocket(CanSocket&& o) noexcept;
  CanSocket& operator=(CanSocket&& o) noexcept;

  // Binds a CAN_RAW socket to ifname, receiving only ids (11-bit) plus error frames.
  // Returns "" on success, else a message naming the interface and what to do.
  std::string open(const std::string& ifname, std::span<const uint32_t> ids,
                   const OpenOptions& opt = {});
  void close() noexcept;
  bool is_open() const noexcept { return fd_ >= 0; }
  int fd() const noexcept { return fd_; }  // for poll/epoll (POLLIN; POLLOUT while pending())
  const std::string& ifname() const noexcept { return ifname_; }

  IoResult send(const can_frame& f) noexcept;
  // Retries queued frames; returns how many are still pending. Call each cycle or on POLLOUT.
  std::size_t flush() noexcept;
  std::size_t pending() const noexcept { return queue_.size(); }
  IoResult recv(RxFrame& out) noexcept;
  // poll() for readability (and writability while frames are pending); false on timeout.
  bool wait(int timeout_ms) noexcept;

  BusStats& stats() noexcept { return stats_; }
  bool bus_off() const noexcept { return bus_off_; }
  int last_errno() const noexcept { return last_errno_; }
  // Bus log on request: every frame written to and read from this socket (error frames too)
  // goes into `log` (candump format, allocation-free ring; nullptr stops logging). The writer
  // must outlive the socket's use; moving the socket detaches it. Sent frames carry the
  // CLOCK_REALTIME of the write, received ones their SO_TIMESTAMP.
  void set_log(CandumpLogWriter* log) noexcept { log_ = log; }

 private:
  enum class Tx : uint8_t { Sent, Busy, Failed };
  Tx write_one(const can_frame& f) noexcept;

  int fd_ = -1;
  std::string ifname_;
  BusStats stats_;
  TxQueue queue_;
  bool bus_off_ = false;
  int last_errno_ = 0;
  uint32_t last_drop_count_ = 0;
  CandumpLogWriter* log_ = nullptr;
};

}  // namespace stickslip::proto
