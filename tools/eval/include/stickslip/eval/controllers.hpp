#pragma once
// The controllers `stickslip eval` runs, in its display order.
#include <string>
#include <vector>

namespace stickslip::eval {

// Today the order of control::controller_names(); eval keeps its own so that the factory's
// names can come from the DBC's value table without changing the tables' row order.
const std::vector<std::string>& controller_order();

}  // namespace stickslip::eval
