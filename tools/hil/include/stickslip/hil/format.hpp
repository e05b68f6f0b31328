#pragma once
// How every report prints a settle time: seconds with two decimals, "never" for a run that
// does not settle (Kpis::settle < 0). The same in `eval`, `hil` and anything else.
#include <cstdio>
#include <string>

namespace stickslip::hil {

inline std::string format_settle(double s) {
  char b[32];
  if (s < 0)
    std::snprintf(b, sizeof b, "never");
  else
    std::snprintf(b, sizeof b, "%.2f", s);
  return b;
}

}  // namespace stickslip::hil
