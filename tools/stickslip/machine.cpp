#include "machine.hpp"

#include <sys/utsname.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

namespace stickslip::cli {
namespace {

// "key\t: value" -> value, for the first CPU's block only.
std::string field(const std::string& text, const std::string& key) {
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    const std::string line = text.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    if (line.empty()) break;  // end of CPU 0's block
    const std::size_t colon = line.find(':');
    if (colon != std::string::npos) {
      std::string k = line.substr(0, colon);
      while (!k.empty() && (k.back() == ' ' || k.back() == '\t')) k.pop_back();
      if (k == key) {
        std::size_t v = colon + 1;
        while (v < line.size() && line[v] == ' ') ++v;
        return line.substr(v);
      }
    }
    if (end == std::string::npos) break;
    pos = end + 1;
  }
  return "";
}

}  // namespace

Machine describe_machine() {
  Machine m;
  std::ifstream in("/proc/cpuinfo");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string name = field(text, "model name"), fam = field(text, "cpu family"),
                    model = field(text, "model"), mhz = field(text, "cpu MHz");
  m.cpu = name;
  if (m.cpu.empty()) {  // not x86 (arm64 has "CPU part", POWER "cpu"): the architecture at least
    utsname u{};
    const std::string other = field(text, "cpu");
    m.cpu = other.empty() ? (uname(&u) == 0 ? std::string(u.machine) : std::string("?")) : other;
  }
  if (!fam.empty()) m.cpu += " (family " + fam + (model.empty() ? "" : ", model " + model) + ")";
  if (!mhz.empty()) m.mhz = std::strtod(mhz.c_str(), nullptr);
  m.cpus = sysconf(_SC_NPROCESSORS_ONLN);
  return m;
}

std::string to_string(const Machine& m) {
  char buf[64];
  std::snprintf(buf, sizeof buf, ", %ld CPUs", m.cpus);
  std::string s = m.cpu + buf;
  if (m.mhz > 0) {
    std::snprintf(buf, sizeof buf, ", %.0f MHz", m.mhz);
    s += buf;
  }
  return s;
}

std::string describe_host() {
  if (const char* h = std::getenv(kHostMachineEnv); h != nullptr && *h != '\0') return h;
  return to_string(describe_machine());
}

}  // namespace stickslip::cli
