#include "stickslip/plant/metrics.hpp"

#include <algorithm>
#include <numeric>

namespace stickslip::plant {

double stick_slip_index(std::span<const double> w) {
  if (w.empty()) return 0;
  const auto [lo, hi] = std::minmax_element(w.begin(), w.end());
  const double mean = std::accumulate(w.begin(), w.end(), 0.0) / static_cast<double>(w.size());
  return mean != 0 ? (*hi - *lo) / (2.0 * mean) : 0.0;
}

double oscillation_period(std::span<const double> w, double dt) {
  if (w.size() < 3) return 0;
  const double mean = std::accumulate(w.begin(), w.end(), 0.0) / static_cast<double>(w.size());
  const auto [lo, hi] = std::minmax_element(w.begin(), w.end());
  const double hyst = 0.1 * (*hi - *lo);  // ignore ripple around the mean
  double first = -1, last = -1;
  int count = 0;
  bool below = w[0] < mean - hyst;
  for (size_t i = 1; i < w.size(); ++i) {
    if (below && w[i] > mean + hyst) {
      below = false;
      const double t = static_cast<double>(i) * dt;
      if (first < 0) first = t;
      last = t;
      ++count;
    } else if (!below && w[i] < mean - hyst) {
      below = true;
    }
  }
  return count >= 2 ? (last - first) / (count - 1) : 0.0;
}

double stuck_fraction(std::span<const double> w, double eps) {
  if (w.empty()) return 0;
  const auto n = std::count_if(w.begin(), w.end(), [&](double v) { return v < eps && v > -eps; });
  return static_cast<double>(n) / static_cast<double>(w.size());
}

}  // namespace stickslip::plant
