#include "plot.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace stickslip::cli {

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

bool run_plot_script(const std::string& script, const std::string& args) {
  namespace fs = std::filesystem;
  fs::path p = fs::path(STICKSLIP_SOURCE_DIR) / "tools" / "plot" / script;
  if (!fs::exists(p)) p = fs::path(STICKSLIP_SOURCE_DIR) / script;  // a path from the source root
  // Debian's interpreter, which has python3-matplotlib; a python3 earlier on PATH (pyenv, venv)
  // may not have it.
  const char* py = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string cmd = std::string(py) + " " + shell_quote(p.string()) + " " + args;
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::fprintf(stderr, "stickslip: warning: plot failed (%s); numbers are written anyway\n",
                 p.filename().c_str());
    return false;
  }
  return true;
}

}  // namespace stickslip::cli
