#pragma once
// Frames the kernel refused for lack of buffers (ENOBUFS/EAGAIN), kept in order to be retried
// without blocking. Fixed capacity: when full the oldest frame goes (fresh data matters more).
#include <linux/can.h>

#include <array>
#include <cstddef>

namespace stickslip::proto {

class TxQueue {
 public:
  static constexpr std::size_t kCapacity = 32;
  // Appends; returns false when the oldest frame had to be dropped to make room.
  bool push(const can_frame& f) noexcept {
    bool kept_all = true;
    if (size_ == kCapacity) {
      pop();
      kept_all = false;
    }
    buf_[(head_ + size_) % kCapacity] = f;
    ++size_;
    return kept_all;
  }
  const can_frame& front() const noexcept { return buf_[head_]; }
  void pop() noexcept {
    head_ = (head_ + 1) % kCapacity;
    --size_;
  }
  bool empty() const noexcept { return size_ == 0; }
  std::size_t size() const noexcept { return size_; }

 private:
  std::array<can_frame, kCapacity> buf_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace stickslip::proto
