#include "stickslip/common/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>
#include <system_error>

#include "stickslip/common/error.hpp"

namespace stickslip {
namespace fs = std::filesystem;

namespace {
std::string random_suffix() {
  std::random_device rd;
  return std::to_string(rd()) + std::to_string(::getpid());
}
void fsync_path(const fs::path& p) {
  int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}
}  // namespace

void write_file_atomic(const fs::path& path, std::string_view contents) {
  fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  fs::path tmp = dir / ("." + path.filename().string() + ".tmp" + random_suffix());
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(path.string(), std::string("cannot create: ") + std::strerror(errno));
  const char* p = contents.data();
  size_t left = contents.size();
  while (left > 0) {
    ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      int e = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw InputError(path.string(), std::string("write failed: ") + std::strerror(e));
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    ::unlink(tmp.c_str());
    throw InputError(path.string(), "fsync/close failed");
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    int e = errno;
    ::unlink(tmp.c_str());
    throw InputError(path.string(), std::string("rename failed: ") + std::strerror(e));
  }
  fsync_path(dir);
}

AtomicDir::AtomicDir(fs::path final_path) : final_(std::move(final_path)) {
  fs::path parent = final_.has_parent_path() ? final_.parent_path() : fs::path(".");
  fs::create_directories(parent);
  staging_ = parent / ("." + final_.filename().string() + ".staging" + random_suffix());
  fs::create_directories(staging_);
}

AtomicDir::~AtomicDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void AtomicDir::commit() {
  // rename(2) cannot replace a non-empty directory: move the old one aside first.
  std::error_code ec;
  fs::path old;
  if (fs::exists(final_)) {
    old = final_.parent_path() / ("." + final_.filename().string() + ".old" + random_suffix());
    fs::rename(final_, old);
  }
  fs::rename(staging_, final_);
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
  fsync_path(final_.has_parent_path() ? final_.parent_path() : fs::path("."));
}

}  // namespace stickslip
