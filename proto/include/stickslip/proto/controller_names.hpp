#pragma once
// The controllers' names as config files, scenario files and the tools spell them ("nmpc",
// "linear-mpc", ...), generated from rig.dbc's ControllerKind value table: the bus, both daemons
// and the tools agree on names and numbers by construction.
#include <string>
#include <string_view>
#include <vector>

namespace stickslip::proto {

const std::vector<std::string>& controller_names();   // in value order (ControllerKind)
int controller_kind(std::string_view name) noexcept;  // -1 if no controller has that name
const char* controller_name(int kind) noexcept;       // "?" outside the value table

}  // namespace stickslip::proto
