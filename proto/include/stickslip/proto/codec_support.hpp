#pragma once
// Pieces the generated codec (rig_messages.hpp) is built from: result codes, DBC bit packing
// for both byte orders, raw/physical conversion with range checks, E2E sealing and checks.
// Real-time safe: no exceptions, no allocation.
#include <linux/can.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "stickslip/proto/crc8.hpp"

namespace stickslip::proto {

enum class EncodeResult : uint8_t { Ok, OutOfRange };

enum class DecodeResult : uint8_t {
  Ok,
  UnknownId,    // not this message (or not a rig-bus id at all)
  RemoteFrame,  // RTR frames carry no data
  WrongDlc,
  BadCrc,
  OutOfRange,   // a signal outside its DBC range (enums: undefined value)
  ReservedBits, // a bit no signal defines is set: a sender on another layout of the message
};

const char* to_string(DecodeResult r) noexcept;

namespace detail {

// Intel (@1): start is the LSB; bits count up through the little-endian 64-bit frame image.
inline uint64_t get_intel(const uint8_t* d, unsigned start, unsigned len) noexcept {
  uint64_t v = 0;
  for (unsigned i = 0; i < 8; ++i) v |= uint64_t{d[i]} << (8 * i);
  const uint64_t mask = len >= 64 ? ~uint64_t{0} : (uint64_t{1} << len) - 1;
  return (v >> start) & mask;
}
inline void put_intel(uint8_t* d, unsigned start, unsigned len, uint64_t raw) noexcept {
  for (unsigned i = 0; i < len; ++i) {
    const unsigned bit = start + i;
    const auto m = static_cast<uint8_t>(1u << (bit % 8));
    d[bit / 8] = static_cast<uint8_t>(((raw >> i) & 1u) ? d[bit / 8] | m : d[bit / 8] & ~m);
  }
}

// Motorola (@0): start is the MSB in DBC "sawtooth" numbering; the next less significant bit
// is start-1, wrapping from bit 0 of a byte to bit 7 of the next byte.
inline unsigned motorola_next(unsigned pos) noexcept { return pos % 8 == 0 ? pos + 15 : pos - 1; }
inline uint64_t get_motorola(const uint8_t* d, unsigned start, unsigned len) noexcept {
  uint64_t v = 0;
  for (unsigned i = 0, pos = start; i < len; ++i, pos = motorola_next(pos))
    v = (v << 1) | ((d[pos / 8] >> (pos % 8)) & 1u);
  return v;
}
inline void put_motorola(uint8_t* d, unsigned start, unsigned len, uint64_t raw) noexcept {
  for (unsigned i = 0, pos = start; i < len; ++i, pos = motorola_next(pos)) {
    const auto m = static_cast<uint8_t>(1u << (pos % 8));
    const bool set = (raw >> (len - 1 - i)) & 1u;
    d[pos / 8] = static_cast<uint8_t>(set ? d[pos / 8] | m : d[pos / 8] & ~m);
  }
}

inline int64_t sign_extend(uint64_t raw, unsigned len) noexcept {
  const uint64_t sign = uint64_t{1} << (len - 1);
  return static_cast<int64_t>((raw ^ sign) - sign);
}
inline int64_t get_intel_signed(const uint8_t* d, unsigned s, unsigned l) noexcept {
  return sign_extend(get_intel(d, s, l), l);
}
inline int64_t get_motorola_signed(const uint8_t* d, unsigned s, unsigned l) noexcept {
  return sign_extend(get_motorola(d, s, l), l);
}
// Unsigned getters as int64_t so generated range checks compare like with like.
inline int64_t get_intel_u(const uint8_t* d, unsigned s, unsigned l) noexcept {
  return static_cast<int64_t>(get_intel(d, s, l));
}
inline int64_t get_motorola_u(const uint8_t* d, unsigned s, unsigned l) noexcept {
  return static_cast<int64_t>(get_motorola(d, s, l));
}

// True if a bit outside `defined` (frame bit byte * 8 + bit) is set in the 8 data bytes.
inline bool undefined_bits_set(const uint8_t* d, uint64_t defined) noexcept {
  uint64_t v = 0;
  for (unsigned i = 0; i < 8; ++i) v |= uint64_t{d[i]} << (8 * i);
  return (v & ~defined) != 0;
}

// Physical -> raw, rounding to the nearest step; false for NaN or outside [raw_min, raw_max].
inline bool to_raw(double phys, double factor, double offset, int64_t raw_min, int64_t raw_max,
                   int64_t& raw) noexcept {
  const double r = std::nearbyint((phys - offset) / factor);
  if (!(r >= static_cast<double>(raw_min) && r <= static_cast<double>(raw_max))) return false;
  raw = static_cast<int64_t>(r);
  return true;
}

inline void begin_frame(can_frame& f, uint32_t id, uint8_t dlc) noexcept {
  std::memset(&f, 0, sizeof f);
  f.can_id = id;
  f.len = dlc;
}

// E2E P1 layout: alive counter in byte 1 bits 0..3, CRC in byte 0 (written last).
inline void seal(can_frame& f, uint32_t id, uint8_t counter) noexcept {
  f.data[1] = static_cast<uint8_t>((f.data[1] & 0xF0u) | (counter & 0x0Fu));
  f.data[0] = frame_crc(id, f.data, f.len);
}
inline uint8_t alive_counter(const can_frame& f) noexcept { return f.data[1] & 0x0Fu; }

// Frame-level checks shared by every message, in the order a receiver counts them.
inline DecodeResult verify(const can_frame& f, uint32_t id, uint8_t dlc) noexcept {
  if ((f.can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG)) || (f.can_id & CAN_SFF_MASK) != id)
    return DecodeResult::UnknownId;
  if (f.can_id & CAN_RTR_FLAG) return DecodeResult::RemoteFrame;
  if (f.len != dlc) return DecodeResult::WrongDlc;
  if (f.data[0] != frame_crc(id, f.data, f.len)) return DecodeResult::BadCrc;
  return DecodeResult::Ok;
}

}  // namespace detail
}  // namespace stickslip::proto
