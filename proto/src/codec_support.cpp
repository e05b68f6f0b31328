#include "stickslip/proto/codec_support.hpp"

#include "stickslip/proto/bus_stats.hpp"

namespace stickslip::proto {

const char* to_string(DecodeResult r) noexcept {
  switch (r) {
    case DecodeResult::Ok: return "ok";
    case DecodeResult::UnknownId: return "unknown id";
    case DecodeResult::RemoteFrame: return "remote frame";
    case DecodeResult::WrongDlc: return "wrong DLC";
    case DecodeResult::BadCrc: return "bad CRC";
    case DecodeResult::OutOfRange: return "out of range";
    case DecodeResult::ReservedBits: return "reserved bit set";
  }
  return "?";
}

std::string describe(const BusStats& s) {
  std::string out;
  for_each_counter(s, [&](const char* name, uint64_t v) {
    if (!out.empty()) out += ' ';
    out += name;
    out += '=';
    out += std::to_string(v);
  });
  return out;
}

}  // namespace stickslip::proto
