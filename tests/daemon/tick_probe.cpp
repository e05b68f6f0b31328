#include "tick_probe.hpp"

#include <linux/audit.h>
#include <linux/filter.h>
#include <linux/seccomp.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <new>

namespace {
thread_local bool t_armed = false;
thread_local uint64_t t_count = 0;
}  // namespace

void* operator new(std::size_t n) {
  if (t_armed) ++t_count;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (t_armed) ++t_count;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void* operator new(std::size_t n, std::align_val_t a) {
  if (t_armed) ++t_count;
  const std::size_t al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace stickslip::testing {

void AllocProbe::arm() noexcept {
  t_count = 0;
  t_armed = true;
}
void AllocProbe::disarm() noexcept { t_armed = false; }
uint64_t AllocProbe::count() noexcept { return t_count; }

SyscallProbe::SyscallProbe() : sup_([this] { supervise(); }) {}

SyscallProbe::~SyscallProbe() {
  stop_.store(true);
  if (sup_.joinable()) sup_.join();
  if (fd_.load() >= 0) close(fd_.load());
}

bool SyscallProbe::install_on_this_thread() {
  sock_filter prog_insns[] = {
      BPF_STMT(BPF_LD | BPF_W | BPF_ABS, offsetof(seccomp_data, arch)),
#if defined(__x86_64__)
      BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, AUDIT_ARCH_X86_64, 1, 0),
#elif defined(__aarch64__)
      BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, AUDIT_ARCH_AARCH64, 1, 0),
#endif
      BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ALLOW),
      BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_USER_NOTIF),
  };
  sock_fprog prog{static_cast<unsigned short>(sizeof prog_insns / sizeof prog_insns[0]),
                  prog_insns};
  if (prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) != 0) {
    why_ = std::string("PR_SET_NO_NEW_PRIVS: ") + std::strerror(errno);
    return false;
  }
  // The supervisor must exist before the filter: once installed, even thread creation from here
  // would wait for it. It starts with no fd and picks it up once set.
  const long fd = syscall(SYS_seccomp, SECCOMP_SET_MODE_FILTER, SECCOMP_FILTER_FLAG_NEW_LISTENER,
                          &prog);
  if (fd < 0) {
    why_ = std::string("seccomp user notification unavailable: ") + std::strerror(errno);
    return false;
  }
  fd_.store(static_cast<int>(fd));
  return true;
}

void SyscallProbe::supervise() {
  while (!stop_.load() && fd_.load() < 0) usleep(1000);
  const int fd = fd_.load();
  if (fd < 0) return;
  seccomp_notif req;
  seccomp_notif_resp resp;
  while (!stop_.load()) {
    pollfd p{fd, POLLIN, 0};
    const int r = poll(&p, 1, 20);
    if (r <= 0) continue;
    if (p.revents & (POLLHUP | POLLERR)) break;  // the watched thread is gone
    std::memset(&req, 0, sizeof req);
    if (ioctl(fd, SECCOMP_IOCTL_NOTIF_RECV, &req) != 0) continue;
    if (armed_.load()) counts_[static_cast<std::size_t>(req.data.nr) % counts_.size()]++;
    std::memset(&resp, 0, sizeof resp);
    resp.id = req.id;
    resp.flags = SECCOMP_USER_NOTIF_FLAG_CONTINUE;
    ioctl(fd, SECCOMP_IOCTL_NOTIF_SEND, &resp);
  }
}

std::set<long> SyscallProbe::seen() const {
  std::set<long> s;
  for (std::size_t i = 0; i < counts_.size(); ++i)
    if (counts_[i].load() > 0) s.insert(static_cast<long>(i));
  return s;
}

std::string SyscallProbe::name(long nr) {
  switch (nr) {
#define N(x) \
  case SYS_##x: return #x;
    N(read) N(write) N(readv) N(writev) N(recvfrom) N(recvmsg) N(recvmmsg) N(sendto) N(sendmsg)
    N(sendmmsg) N(futex) N(clock_gettime) N(clock_nanosleep) N(nanosleep) N(mmap) N(munmap)
    N(brk) N(openat) N(close) N(poll) N(ppoll) N(ioctl) N(getpid) N(gettid) N(madvise)
    N(mprotect) N(rt_sigprocmask) N(sched_yield) N(exit) N(epoll_wait)
#undef N
    default: return "syscall#" + std::to_string(nr);
  }
}

}  // namespace stickslip::testing
