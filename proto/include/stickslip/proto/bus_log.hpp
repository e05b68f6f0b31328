#pragma once
// A process's bus log on request (`--bus-log FILE` of stickslipd and plant_sim): every frame the
// process sends or receives on its socket, in candump's log format, readable by canplayer and
// by read_candump_log. The socket thread only formats into a lock-free ring (no allocation, no
// system call); a flusher thread writes the ring to FILE every 100 ms and on destruction.
// What the log holds is the process's view: frames its kernel filter lets through, plus its own.
#include <cstdint>
#include <string>

#include "stickslip/proto/can_socket.hpp"
#include "stickslip/proto/candump_log.hpp"

namespace stickslip::proto {

class BusLog {
 public:
  // Creates FILE (truncating it) and attaches to sock; throws InputError naming FILE if it
  // cannot be created. Single producer: only the thread that uses sock may send/recv on it.
  BusLog(CanSocket& sock, const std::string& path, std::size_t ring_bytes = 1u << 20);
  ~BusLog();  // detaches, then writes what is left
  BusLog(const BusLog&) = delete;
  BusLog& operator=(const BusLog&) = delete;

  const std::string& path() const noexcept { return path_; }
  uint64_t logged() const noexcept { return writer_.logged(); }
  uint64_t dropped() const noexcept { return writer_.dropped(); }  // ring full: flusher behind
  // "bus log FILE: N frames, M dropped (ring full)": the line each daemon prints at exit.
  std::string summary() const;

 private:
  CanSocket& sock_;
  std::string path_;
  CandumpLogWriter writer_;
  LogFlusher flusher_;
};

}  // namespace stickslip::proto
