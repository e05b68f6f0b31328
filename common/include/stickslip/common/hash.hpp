#pragma once
// FNV-1a 64-bit: identifies the config a commissioning artifact came from (not cryptographic).
#include <cstdint>
#include <string>
#include <string_view>

namespace stickslip {
std::uint64_t fnv1a64(std::string_view data);
std::string hex64(std::uint64_t v);
}  // namespace stickslip
