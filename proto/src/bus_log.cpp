#include "stickslip/proto/bus_log.hpp"

namespace stickslip::proto {

BusLog::BusLog(CanSocket& sock, const std::string& path, std::size_t ring_bytes)
    : sock_(sock), path_(path), writer_(sock.ifname(), ring_bytes), flusher_(writer_, path) {
  sock_.set_log(&writer_);
}

BusLog::~BusLog() { sock_.set_log(nullptr); }  // flusher_ then writes the rest, before writer_ goes

}  // namespace stickslip::proto
