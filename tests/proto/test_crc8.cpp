// CRC-8/SAE-J1850 against the catalogue check value and AUTOSAR's published examples.
#include <catch2/catch.hpp>

#include <array>
#include <cstring>

#include "stickslip/proto/crc8.hpp"

using namespace stickslip::proto;

template <std::size_t N>
static uint8_t crc(const std::array<uint8_t, N>& a) {
  return crc8_sae_j1850(a.data(), a.size());
}

TEST_CASE("CRC-8/SAE-J1850 check value over \"123456789\" is 0x4B") {
  const char* s = "123456789";
  REQUIRE(crc8_sae_j1850(reinterpret_cast<const uint8_t*>(s), std::strlen(s)) == 0x4B);
}

TEST_CASE("CRC-8/SAE-J1850 matches the AUTOSAR CRC library examples") {
  CHECK(crc(std::array<uint8_t, 4>{0x00, 0x00, 0x00, 0x00}) == 0x59);
  CHECK(crc(std::array<uint8_t, 3>{0xF2, 0x01, 0x83}) == 0x37);
  CHECK(crc(std::array<uint8_t, 4>{0x0F, 0xAA, 0x00, 0x55}) == 0x79);
  CHECK(crc(std::array<uint8_t, 4>{0x00, 0xFF, 0x55, 0x11}) == 0xB8);
  CHECK(crc(std::array<uint8_t, 9>{0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF}) == 0xCB);
  CHECK(crc(std::array<uint8_t, 3>{0x92, 0x6B, 0x55}) == 0x8C);
  CHECK(crc(std::array<uint8_t, 4>{0xFF, 0xFF, 0xFF, 0xFF}) == 0x74);
}

TEST_CASE("frame CRC covers the CAN id low byte, high byte, then bytes 1..7") {
  const uint8_t data[8] = {0, 0x05, 0x39, 0x30, 0, 0, 0, 0};
  const std::array<uint8_t, 9> stream{0x00, 0x01, 0x05, 0x39, 0x30, 0, 0, 0, 0};
  CHECK(frame_crc(0x100, data, 8) == crc(stream));
  CHECK(frame_crc(0x200, data, 8) != frame_crc(0x100, data, 8));  // data id matters
}
