#include "stickslip/proto/can_socket.hpp"

#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <ctime>

#include "stickslip/proto/candump_log.hpp"
#include "stickslip/runtime/clock.hpp"

namespace stickslip::proto {

namespace {
uint64_t realtime_ns() noexcept { return static_cast<uint64_t>(runtime::realtime_ns()); }
}  // namespace

void classify_error_frame(const can_frame& f, BusStats& s, bool& bus_off) noexcept {
  ++s.error_frames;
  const canid_t cls = f.can_id & CAN_ERR_MASK;
  if (cls & CAN_ERR_BUSOFF) {
    if (!bus_off) ++s.bus_off;
    bus_off = true;
  }
  if (cls & CAN_ERR_RESTARTED) {
    ++s.restarts;
    bus_off = false;
  }
  if (cls & CAN_ERR_CRTL) ++s.controller_errors;
  if (cls & (CAN_ERR_PROT | CAN_ERR_ACK | CAN_ERR_BUSERROR | CAN_ERR_TRX | CAN_ERR_LOSTARB))
    ++s.protocol_errors;
}

CanSocket::~CanSocket() { close(); }

CanSocket::CanSocket(CanSocket&& o) noexcept { *this = std::move(o); }

CanSocket& CanSocket::operator=(CanSocket&& o) noexcept {
  if (this != &o) {
    close();
    fd_ = o.fd_;
    o.fd_ = -1;
    ifname_ = std::move(o.ifname_);
    stats_ = o.stats_;
    queue_ = o.queue_;
    bus_off_ = o.bus_off_;
    last_errno_ = o.last_errno_;
    last_drop_count_ = o.last_drop_count_;
    log_ = nullptr;  // a BusLog is bound to the socket object it was made with: moving detaches
    o.log_ = nullptr;
  }
  return *this;
}

void CanSocket::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

std::string CanSocket::open(const std::string& ifname, std::span<const uint32_t> ids,
                            const OpenOptions& opt) {
  close();
  const std::string where = "CAN interface '" + ifname + "': ";
  if (ifname.empty() || ifname.size() >= IFNAMSIZ) return where + "bad interface name";
  std::array<can_filter, 32> filters{};
  if (ids.size() > filters.size()) return where + "too many ids to filter";
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] > CAN_SFF_MASK) return where + "id filter only takes 11-bit ids";
    filters[i] = {ids[i], CAN_SFF_MASK | CAN_EFF_FLAG};  // RTR passes: the receiver counts it
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0)
    return where + "cannot create a CAN_RAW socket: " + std::strerror(errno) +
           (errno == EAFNOSUPPORT ? " (kernel without CAN; run under tools/vcan-run)" : "");
  auto fail = [&](const std::string& what) {
    const std::string msg = where + what + ": " + std::strerror(errno);
    ::close(fd);
    return msg;
  };
  const unsigned index = if_nametoindex(ifname.c_str());
  if (index == 0)
    return fail("no such interface (create it: ip link add dev " + ifname +
                " type vcan && ip link set up " + ifname + ")");
  const int on = 1;
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  const int own = opt.receive_own ? 1 : 0;
  if (!opt.all_ids &&
      setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                 static_cast<socklen_t>(ids.size() * sizeof(can_filter))) < 0)
    return fail("CAN_RAW_FILTER");
  if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0)
    return fail("CAN_RAW_ERR_FILTER");
  if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own) < 0)
    return fail("CAN_RAW_RECV_OWN_MSGS");
  if (setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) < 0) return fail("SO_TIMESTAMP");
  if (setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0) return fail("SO_RXQ_OVFL");
  if (opt.rcvbuf_bytes > 0 &&
      setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &opt.rcvbuf_bytes, sizeof opt.rcvbuf_bytes) < 0)
    return fail("SO_RCVBUF");
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) return fail("bind");
  fd_ = fd;
  ifname_ = ifname;
  bus_off_ = false;
  last_drop_count_ = 0;
  return {};
}

CanSocket::Tx CanSocket::write_one(const can_frame& f) noexcept {
  const ssize_t n = ::write(fd_, &f, sizeof f);
  if (n == static_cast<ssize_t>(sizeof f)) {
    ++stats_.tx_frames;
    if (log_) log_->log(f, realtime_ns());
    return Tx::Sent;
  }
  last_errno_ = n < 0 ? errno : EIO;
  if (n < 0 && (errno == ENOBUFS || errno == EAGAIN)) return Tx::Busy;
  ++stats_.io_errors;
  return Tx::Failed;
}

IoResult CanSocket::send(const can_frame& f) noexcept {
  if (fd_ < 0) return IoResult::Error;
  if (queue_.empty()) {
    const Tx t = write_one(f);
    if (t == Tx::Sent) return IoResult::Ok;
    if (t == Tx::Failed) return IoResult::Error;
  }
  ++stats_.tx_retries;  // busy now, or behind frames that are: keep the order
  if (!queue_.push(f)) ++stats_.tx_dropped;
  flush();
  return queue_.empty() ? IoResult::Ok : IoResult::Queued;
}

std::size_t CanSocket::flush() noexcept {
  while (fd_ >= 0 && !queue_.empty()) {
    const Tx t = write_one(queue_.front());
    if (t == Tx::Busy) break;
    if (t == Tx::Failed) ++stats_.tx_dropped;
    queue_.pop();
  }
  return queue_.size();
}

IoResult CanSocket::recv(RxFrame& out) noexcept {
  if (fd_ < 0) return IoResult::Error;
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval)) + CMSG_SPACE(sizeof(uint32_t))];
  iovec iov{&out.frame, sizeof out.frame};
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK) return IoResult::WouldBlock;
    last_errno_ = errno;
    ++stats_.io_errors;
    return IoResult::Error;
  }
  if (n != static_cast<ssize_t>(sizeof(can_frame))) {  // CAN FD frame on an FD-enabled bus
    ++stats_.dlc_errors;
    ++stats_.rx_frames;
    return IoResult::WouldBlock;
  }
  out.timestamp_ns = 0;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SCM_TIMESTAMP) {
      timeval tv;
      std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
      out.timestamp_ns = static_cast<uint64_t>(tv.tv_sec) * 1000000000u +
                         static_cast<uint64_t>(tv.tv_usec) * 1000u;
    } else if (c->cmsg_type == SO_RXQ_OVFL) {
      uint32_t drops;
      std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
      stats_.rx_overflows += drops - last_drop_count_;  // cumulative in the kernel
      last_drop_count_ = drops;
    }
  }
  if (log_) log_->log(out.frame, out.timestamp_ns ? out.timestamp_ns : realtime_ns());
  if (out.frame.can_id & CAN_ERR_FLAG) {
    classify_error_frame(out.frame, stats_, bus_off_);
    return IoResult::ErrorFrame;
  }
  return IoResult::Ok;
}

bool CanSocket::wait(int timeout_ms) noexcept {
  pollfd p{fd_, static_cast<short>(POLLIN | (queue_.empty() ? 0 : POLLOUT)), 0};
  const int r = ::poll(&p, 1, timeout_ms);
  if (r > 0 && (p.revents & POLLOUT)) flush();
  return r > 0;
}

}  // namespace stickslip::proto
