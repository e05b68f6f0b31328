#include "stickslip/proto/bus_log.hpp"

#include <cstdio>

namespace stickslip::proto {

BusLog::BusLog(CanSocket& sock, const std::string& path, std::size_t ring_bytes)
    : sock_(sock), path_(path), writer_(sock.ifname(), ring_bytes), flusher_(writer_, path) {
  sock_.set_log(&writer_);
}

BusLog::~BusLog() { sock_.set_log(nullptr); }  // flusher_ then writes the rest, before writer_ goes

std::string BusLog::summary() const {
  char line[64];
  std::snprintf(line, sizeof line, ": %llu frames, %llu dropped (ring full)",
                static_cast<unsigned long long>(logged()), static_cast<unsigned long long>(dropped()));
  return "bus log " + path_ + line;
}

}  // namespace stickslip::proto
