#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "stickslip/common/error.hpp"
#include "stickslip/proto/candump_log.hpp"

namespace stickslip::proto {

LogFlusher::LogFlusher(CandumpLogWriter& writer, const std::string& path, int period_ms)
    : writer_(writer), fd_(::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)) {
  if (fd_ < 0) throw InputError(path, std::string("cannot create bus log: ") + std::strerror(errno));
  thread_ = std::thread([this, period_ms] {
    // File I/O never at the control path's SCHED_FIFO priority (inherited from the creator).
    sched_param sp{};
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
    while (!stop_.load(std::memory_order_acquire)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(period_ms));
      writer_.drain(fd_);
    }
  });
}

LogFlusher::~LogFlusher() {
  stop_.store(true, std::memory_order_release);
  thread_.join();
  writer_.drain(fd_);
  ::close(fd_);
}

}  // namespace stickslip::proto
