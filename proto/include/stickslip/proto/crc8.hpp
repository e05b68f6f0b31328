#pragma once
// CRC-8/SAE-J1850 as AUTOSAR E2E profile 1 uses it: poly 0x1D, init 0xFF, xor-out 0xFF,
// no reflection; check value 0x4B over "123456789". Table-free: 10 bytes per frame is cheap.
#include <cstddef>
#include <cstdint>

namespace stickslip::proto {

// Continues a CRC over more bytes; start with kCrc8Init, finish with crc8_finish.
constexpr uint8_t kCrc8Init = 0xFF;
constexpr uint8_t crc8_update(uint8_t crc, const uint8_t* data, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    crc = static_cast<uint8_t>(crc ^ data[i]);
    for (int b = 0; b < 8; ++b)
      crc = static_cast<uint8_t>((crc & 0x80u) ? (crc << 1) ^ 0x1Du : crc << 1);
  }
  return crc;
}
constexpr uint8_t crc8_finish(uint8_t crc) noexcept { return static_cast<uint8_t>(crc ^ 0xFFu); }
constexpr uint8_t crc8_sae_j1850(const uint8_t* data, std::size_t n) noexcept {
  return crc8_finish(crc8_update(kCrc8Init, data, n));
}

// The E2E CRC of a rig-bus frame: over the data id (CAN id low byte, then high byte, as
// E2E P1 "both bytes" mode), then payload bytes 1..dlc-1 (byte 0 holds the CRC itself).
constexpr uint8_t frame_crc(uint32_t can_id, const uint8_t* data, std::size_t dlc) noexcept {
  const uint8_t id[2] = {static_cast<uint8_t>(can_id & 0xFFu),
                         static_cast<uint8_t>((can_id >> 8) & 0xFFu)};
  uint8_t crc = crc8_update(kCrc8Init, id, 2);
  if (dlc > 1) crc = crc8_update(crc, data + 1, dlc - 1);
  return crc8_finish(crc);
}

}  // namespace stickslip::proto
