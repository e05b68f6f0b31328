#pragma once
// The unit and meaning of each config key, for `stickslip config reference` (the type, range and
// default come from the loaders themselves). A key the loaders read without an entry here, or an
// entry no loader reads, fails that command and ctest `config_reference`.
#include <span>
#include <string_view>

namespace stickslip::cli {

struct KeyMeaning {
  std::string_view kind;  // well, controllers, stickslipd, plant_sim, scenario
  std::string_view key;   // as the reference writes it: table.key, array rows as []
  std::string_view unit;  // "" for a dimensionless or non-numeric key
  std::string_view meaning;
};

std::span<const KeyMeaning> key_meanings();
const KeyMeaning* key_meaning(std::string_view kind, std::string_view key);

}  // namespace stickslip::cli
