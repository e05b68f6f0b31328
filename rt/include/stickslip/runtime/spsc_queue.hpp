#pragma once
// A bounded single-producer single-consumer queue over preallocated storage. Lock-free and
// wait-free on both sides: push/pop are a few atomic loads and stores, never a syscall or an
// allocation. A full queue refuses the push and counts it (the real-time producer never waits
// for the consumer).
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace stickslip::runtime {

template <class T, std::size_t N>
class SpscQueue {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "capacity must be a power of two");
  static_assert(std::is_trivially_copyable_v<T>, "records are copied as plain data");

 public:
  // Producer side.
  bool try_push(const T& v) noexcept {
    const uint64_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_cache_ >= N) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (h - tail_cache_ >= N) {
        dropped_.fetch_add(1, std::memory_order_relaxed);
        return false;
      }
    }
    slots_[h & (N - 1)] = v;
    head_.store(h + 1, std::memory_order_release);
    return true;
  }
  // Consumer side.
  bool try_pop(T& out) noexcept {
    const uint64_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (t == head_cache_) return false;
    }
    out = slots_[t & (N - 1)];
    tail_.store(t + 1, std::memory_order_release);
    return true;
  }
  uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  // Approximate (exact when both sides are quiet).
  std::size_t size() const noexcept {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) -
                                    tail_.load(std::memory_order_acquire));
  }
  static constexpr std::size_t capacity() noexcept { return N; }

 private:
  alignas(64) std::atomic<uint64_t> head_{0};
  uint64_t tail_cache_ = 0;  // producer's view of tail_
  alignas(64) std::atomic<uint64_t> tail_{0};
  uint64_t head_cache_ = 0;  // consumer's view of head_
  alignas(64) std::atomic<uint64_t> dropped_{0};
  std::array<T, N> slots_{};
};

}  // namespace stickslip::runtime
