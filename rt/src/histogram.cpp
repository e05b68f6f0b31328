#include "stickslip/runtime/histogram.hpp"

#include <cstdio>

namespace stickslip::runtime {

std::string LatencyHistogram::ascii(const char* unit_label) const {
  static const int64_t edges_us[] = {1,    2,    5,     10,    20,    50,     100,    200,
                                     500,  1000, 2000,  5000,  10000, 20000,  50000,  100000};
  std::string out;
  if (count_ == 0) return "  (no samples)\n";
  int64_t lo = 0;
  for (int64_t e : edges_us) {
    const int64_t hi_ns = e * 1000;
    uint64_t n = 0;
    for (std::size_t i = static_cast<std::size_t>(lo / bin_);
         i < bins_.size() && static_cast<int64_t>(i) * bin_ < hi_ns; ++i)
      n += bins_[i];
    if (n > 0) {
      char line[160];
      const int bar = static_cast<int>(50.0 * static_cast<double>(n) / static_cast<double>(count_) + 0.999);
      std::snprintf(line, sizeof line, "  %7lld..%-7lld %s %10llu |%.*s\n",
                    static_cast<long long>(lo / 1000), static_cast<long long>(e), unit_label,
                    static_cast<unsigned long long>(n), bar,
                    "##################################################");
      out += line;
    }
    lo = hi_ns;
  }
  const uint64_t above = count_above(lo);
  if (above > 0) {
    char line[120];
    std::snprintf(line, sizeof line, "  >%lld %s %10llu\n", static_cast<long long>(lo / 1000),
                  unit_label, static_cast<unsigned long long>(above));
    out += line;
  }
  return out;
}

}  // namespace stickslip::runtime
