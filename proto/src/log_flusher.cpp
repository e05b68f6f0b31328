#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "stickslip/common/error.hpp"
#include "stickslip/proto/candump_log.hpp"

namespace stickslip::proto {

// The runtime's periodic thread drains at normal priority (never the control path's SCHED_FIFO,
// which it would inherit from its creator) and once more when stopped.
LogFlusher::LogFlusher(CandumpLogWriter& writer, const std::string& path, int period_ms)
    : writer_(writer), fd_(::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)) {
  if (fd_ < 0) throw InputError(path, std::string("cannot create bus log: ") + std::strerror(errno));
  thread_.start([this] { writer_.drain(fd_); }, std::chrono::milliseconds(period_ms));
}

LogFlusher::~LogFlusher() {
  thread_.stop();
  ::close(fd_);
}

}  // namespace stickslip::proto
