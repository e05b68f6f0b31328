#pragma once
// Helpers for the tests that run on a real vcan0 (under tools/vcan-run): clocks, can-utils
// child processes, frame text for cansend.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "stickslip/proto/can_socket.hpp"
#include "stickslip/proto/candump_log.hpp"

namespace vcan_test {

inline const char* kIf = "vcan0";

inline uint64_t mono_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000u + static_cast<uint64_t>(ts.tv_nsec);
}

inline void sleep_ms(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

// "123#DEADBEEF" as cansend takes it.
inline std::string cansend_arg(const can_frame& f) {
  char buf[128];
  const std::size_t n = stickslip::proto::format_candump_line(f, 0, "x", buf, sizeof buf);
  std::string line(buf, n - 1);
  return line.substr(line.rfind(' ') + 1);
}

// A child process (can-utils) with stdout to a file; killed with SIGINT if still running.
class Child {
 public:
  Child(std::vector<std::string> argv, const std::string& out_path = "/dev/null") {
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      std::vector<char*> a;
      for (auto& s : argv) a.push_back(s.data());
      a.push_back(nullptr);
      execvp(a[0], a.data());
      _exit(127);
    }
  }
  // Waits up to timeout_ms for exit; returns the exit status, or -1 after killing it.
  int wait(int timeout_ms) {
    for (int t = 0; t <= timeout_ms; t += 5) {
      int st = 0;
      if (waitpid(pid_, &st, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      sleep_ms(5);
    }
    stop();
    return -1;
  }
  void stop() {
    if (pid_ > 0) {
      kill(pid_, SIGINT);
      waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
  }
  ~Child() { stop(); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

 private:
  pid_t pid_ = -1;
};

inline int run(const std::vector<std::string>& argv, int timeout_ms = 5000) {
  return Child(argv).wait(timeout_ms);
}

// Reads everything available within ms, handing each received data frame to f.
template <class F>
void drain(stickslip::proto::CanSocket& s, int ms, F&& f) {
  const uint64_t end = mono_ns() + static_cast<uint64_t>(ms) * 1000000u;
  stickslip::proto::RxFrame rx;
  while (mono_ns() < end) {
    if (!s.wait(5)) continue;
    while (true) {
      const auto r = s.recv(rx);
      if (r == stickslip::proto::IoResult::WouldBlock) break;
      if (r == stickslip::proto::IoResult::Ok) f(rx);
    }
  }
}

}  // namespace vcan_test
