#include <linux/can/error.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "stickslip/proto/candump_log.hpp"

namespace stickslip::proto {

namespace {
constexpr char kHex[] = "0123456789ABCDEF";
void put_hex(char* p, uint32_t v, int digits) noexcept {
  for (int i = digits - 1; i >= 0; --i, v >>= 4) p[i] = kHex[v & 0xFu];
}
constexpr std::size_t kMaxLine = 96;
}  // namespace

std::size_t format_candump_line(const can_frame& f, uint64_t ns, std::string_view ifname,
                                char* buf, std::size_t size) noexcept {
  if (size < kMaxLine || ifname.size() >= IFNAMSIZ) return 0;
  char* p = buf;
  *p++ = '(';
  uint64_t sec = ns / 1000000000u;
  char digits[20];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + sec % 10);
    sec /= 10;
  } while (sec);
  while (n) *p++ = digits[--n];
  *p++ = '.';
  uint64_t usec = (ns / 1000u) % 1000000u;
  for (int i = 5; i >= 0; --i, usec /= 10) p[i] = static_cast<char>('0' + usec % 10);
  p += 6;
  *p++ = ')';
  *p++ = ' ';
  std::memcpy(p, ifname.data(), ifname.size());
  p += ifname.size();
  *p++ = ' ';
  if (f.can_id & CAN_ERR_FLAG) {
    put_hex(p, f.can_id & (CAN_ERR_MASK | CAN_ERR_FLAG), 8);
    p += 8;
  } else if (f.can_id & CAN_EFF_FLAG) {
    put_hex(p, f.can_id & CAN_EFF_MASK, 8);
    p += 8;
  } else {
    put_hex(p, f.can_id & CAN_SFF_MASK, 3);
    p += 3;
  }
  *p++ = '#';
  const unsigned len = std::min<unsigned>(f.len, CAN_MAX_DLEN);
  if (f.can_id & CAN_RTR_FLAG) {
    *p++ = 'R';
    if (len) *p++ = static_cast<char>('0' + len);
  } else {
    for (unsigned i = 0; i < len; ++i, p += 2) put_hex(p, f.data[i], 2);
  }
  *p++ = '\n';
  return static_cast<std::size_t>(p - buf);
}

CandumpLogWriter::CandumpLogWriter(std::string ifname, std::size_t capacity_bytes)
    : ifname_(std::move(ifname)), ring_(std::max<std::size_t>(capacity_bytes, kMaxLine)) {}

bool CandumpLogWriter::log(const can_frame& f, uint64_t realtime_ns) noexcept {
  char line[kMaxLine];
  const std::size_t n = format_candump_line(f, realtime_ns, ifname_, line, sizeof line);
  const std::size_t head = head_.load(std::memory_order_relaxed);
  const std::size_t tail = tail_.load(std::memory_order_acquire);
  if (n == 0 || ring_.size() - (head - tail) < n) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  const std::size_t at = head % ring_.size();
  const std::size_t first = std::min(n, ring_.size() - at);
  std::memcpy(&ring_[at], line, first);
  std::memcpy(&ring_[0], line + first, n - first);
  head_.store(head + n, std::memory_order_release);
  logged_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

template <class Sink>
bool CandumpLogWriter::drain_with(Sink&& sink) {
  const std::size_t head = head_.load(std::memory_order_acquire);
  std::size_t tail = tail_.load(std::memory_order_relaxed);
  while (tail != head) {
    const std::size_t at = tail % ring_.size();
    const std::size_t chunk = std::min(head - tail, ring_.size() - at);
    if (!sink(&ring_[at], chunk)) return false;
    tail += chunk;
    tail_.store(tail, std::memory_order_release);
  }
  return true;
}

bool CandumpLogWriter::drain(int fd) {
  return drain_with([fd](const char* p, std::size_t n) {
    while (n) {
      const ssize_t w = ::write(fd, p, n);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) return false;
      p += w;
      n -= static_cast<std::size_t>(w);
    }
    return true;
  });
}

void CandumpLogWriter::drain(std::string& out) {
  drain_with([&out](const char* p, std::size_t n) {
    out.append(p, n);
    return true;
  });
}

}  // namespace stickslip::proto
