#include "stickslip/hil/process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <thread>

namespace stickslip::hil {
namespace fs = std::filesystem;

namespace {
fs::path self_dir() { return fs::read_symlink("/proc/self/exe").parent_path(); }
}  // namespace

std::string find_program(const std::string& name, const std::string& bin_dir) {
  std::vector<fs::path> c;
  if (!bin_dir.empty()) c.push_back(fs::path(bin_dir) / name);
  c.push_back(self_dir() / ".." / "bin" / name);
  c.push_back(self_dir() / name);
  for (const auto& p : c)
    if (fs::exists(p)) return fs::weakly_canonical(p).string();
  return name;
}

pid_t spawn(const std::vector<std::string>& argv, const std::string& out_path) {
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int fd = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    std::vector<char*> a;
    for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    execvp(a[0], a.data());
    _exit(127);
  }
  return pid;
}

int wait_for(pid_t pid, double timeout_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    int st = 0;
    const pid_t r = waitpid(pid, &st, WNOHANG);
    if (r == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    if (r < 0) return -2;
    if (std::chrono::steady_clock::now() >= until) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

int terminate(pid_t pid, double grace_s) {
  kill(pid, SIGTERM);
  int r = wait_for(pid, grace_s);
  if (r == -1) {
    kill(pid, SIGKILL);
    r = wait_for(pid, 2.0);
  }
  return r;
}

void kill_now(pid_t pid) {
  kill(pid, SIGKILL);
  wait_for(pid, 5.0);
}

void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

}  // namespace stickslip::hil
