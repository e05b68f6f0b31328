#include "stickslip/hil/vcan.hpp"

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <vector>

namespace stickslip::hil {
namespace fs = std::filesystem;

namespace {
// The original command line.
std::vector<std::string> self_argv() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::vector<std::string> v;
  std::string s;
  while (std::getline(in, s, '\0')) v.push_back(s);
  return v;
}

std::string shell_word(const std::string& s) {
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}
}  // namespace

bool inside_vcan() {
  const char* e = std::getenv("STICKSLIP_IN_VCAN");
  return e && std::string(e) == "1";
}

int reexec_in_vcan(double timeout_s, const std::string& host_description) {
  std::vector<std::string> argv = self_argv();
  // exec: vcan-run replaces the shell, so a Ctrl-C reaches it (it stops the command and reports
  // its status) rather than killing a shell in between.
  std::string cmd = "exec env STICKSLIP_IN_VCAN=1 " + std::string(kHostMachineEnv) + "=" + shell_word(host_description) + " ";
  cmd += std::string(STICKSLIP_SOURCE_DIR) + "/tools/vcan-run --timeout " +
         std::to_string(static_cast<long>(timeout_s)) + " --";
  argv[0] = fs::read_symlink("/proc/self/exe").string();
  for (const auto& a : argv) cmd += " " + shell_word(a);
  const int r = std::system(cmd.c_str());
  const int rc = WIFEXITED(r) ? WEXITSTATUS(r) : 1;
  if (rc == 77) std::exit(77);  // vcan-run said why: no vcan this build can run on (skipped)
  return rc;
}

}  // namespace stickslip::hil
