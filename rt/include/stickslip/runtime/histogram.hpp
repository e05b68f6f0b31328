#pragma once
// Latency histogram with 1 us bins up to a configured range (storage allocated up front;
// record() allocates nothing). Percentiles are bin upper edges, so they never understate.
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace stickslip::runtime {

class LatencyHistogram {
 public:
  explicit LatencyHistogram(int64_t range_ns = 100'000'000, int64_t bin_ns = 1'000)
      : bin_(bin_ns), bins_(static_cast<std::size_t>(range_ns / bin_ns) + 1, 0) {}
  void record(int64_t ns) noexcept {
    if (ns < 0) ns = 0;
    const auto b = static_cast<std::size_t>(ns / bin_);
    ++bins_[std::min(b, bins_.size() - 1)];
    ++count_;
    max_ = std::max(max_, ns);
    sum_ += static_cast<double>(ns);
  }
  uint64_t count() const noexcept { return count_; }
  int64_t max() const noexcept { return max_; }
  double mean() const noexcept { return count_ ? sum_ / static_cast<double>(count_) : 0.0; }
  // p in [0, 100]; the upper edge of the bin holding that rank (max() for the overflow bin).
  int64_t percentile(double p) const noexcept {
    if (count_ == 0) return 0;
    const auto rank = static_cast<uint64_t>(std::max(1.0, p / 100.0 * static_cast<double>(count_) + 0.5));
    uint64_t acc = 0;
    for (std::size_t i = 0; i < bins_.size(); ++i) {
      acc += bins_[i];
      if (acc >= rank) return i + 1 == bins_.size() ? max_ : static_cast<int64_t>(i + 1) * bin_;
    }
    return max_;
  }
  uint64_t count_above(int64_t ns) const noexcept {
    uint64_t n = 0;
    for (std::size_t i = static_cast<std::size_t>(std::max<int64_t>(0, ns / bin_)); i < bins_.size(); ++i) n += bins_[i];
    return n;
  }
  // Text histogram on log-spaced buckets (1, 2, 5, 10, ... us), one line per non-empty bucket.
  std::string ascii(const char* unit_label = "us") const;
  int64_t bin_ns() const noexcept { return bin_; }
  const std::vector<uint64_t>& bins() const noexcept { return bins_; }

 private:
  int64_t bin_;
  std::vector<uint64_t> bins_;
  uint64_t count_ = 0;
  int64_t max_ = 0;
  double sum_ = 0;
};

}  // namespace stickslip::runtime
