#pragma once
// Numbers written into TOML files by the tools (effective settings, tuned layers).
#include <string>

namespace stickslip {

// v as a TOML float in the fewest digits that read back as v ("0.04", "250000.0", "1e-05", "inf").
std::string toml_float(double v);

}  // namespace stickslip
