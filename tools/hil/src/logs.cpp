#include "stickslip/hil/logs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "stickslip/common/error.hpp"

namespace stickslip::hil {

const std::vector<double>& Csv::col(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return cols[i];
  throw InputError(name, "column missing");
}
const std::vector<std::string>& Csv::txt(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) {
      if (text[i].size() != rows()) throw InputError(name, "column read without its text");
      return text[i];
    }
  throw InputError(name, "column missing");
}
std::size_t Csv::rows() const { return cols.empty() ? 0 : cols[0].size(); }

namespace {
void read_row(const std::string& line, const std::vector<char>& keep, Csv& c) {
  std::stringstream ls(line);
  std::string cell;
  std::size_t i = 0;
  while (std::getline(ls, cell, ',') && i < c.header.size()) {
    char* end = nullptr;
    const double v = std::strtod(cell.c_str(), &end);
    c.cols[i].push_back(end != cell.c_str() ? v : std::nan(""));
    if (keep[i]) c.text[i].push_back(cell);
    ++i;
  }
  for (; i < c.header.size(); ++i) {
    c.cols[i].push_back(std::nan(""));
    if (keep[i]) c.text[i].emplace_back();
  }
}

Csv read_csv_keeping(const fs::path& p, const std::vector<std::string>* text_columns) {
  std::ifstream in(p);
  if (!in) throw InputError(p.string(), "cannot open");
  Csv c;
  std::string line;
  if (!std::getline(in, line)) return c;
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ',');) c.header.push_back(cell);
  c.cols.resize(c.header.size());
  c.text.resize(c.header.size());
  std::vector<char> keep(c.header.size(), text_columns == nullptr);
  if (text_columns)
    for (const std::string& name : *text_columns) {
      const auto it = std::find(c.header.begin(), c.header.end(), name);
      if (it == c.header.end()) throw InputError(p.string(), "no column '" + name + "'");
      keep[static_cast<std::size_t>(it - c.header.begin())] = 1;
    }
  while (std::getline(in, line))
    if (!line.empty()) read_row(line, keep, c);
  return c;
}
}  // namespace

Csv read_csv(const fs::path& p) { return read_csv_keeping(p, nullptr); }
Csv read_csv(const fs::path& p, const std::vector<std::string>& text_columns) {
  return read_csv_keeping(p, &text_columns);
}

double percentile(std::vector<double> v, double p) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double r = p / 100.0 * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(r);
  const double f = r - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

uint64_t BusLogSummary::total_frames() const {
  uint64_t n = 0;
  for (const auto& [id, k] : frames) n += k;
  return n;
}
uint64_t BusLogSummary::total_gaps() const {
  uint64_t n = 0;
  for (const auto& [id, k] : gaps) n += k;
  return n;
}

BusLogSummary summarize_bus_log(const fs::path& p) {
  BusLogSummary s;
  std::ifstream in(p);
  std::string line;
  std::map<unsigned, int> last;
  while (std::getline(in, line)) {
    const auto sp = line.rfind(' ');
    const auto hash = line.find('#', sp == std::string::npos ? 0 : sp);
    if (sp == std::string::npos || hash == std::string::npos) continue;
    const unsigned id = static_cast<unsigned>(std::strtoul(line.substr(sp + 1, hash - sp - 1).c_str(), nullptr, 16));
    ++s.frames[id];
    const std::string data = line.substr(hash + 1);
    if (data.size() < 4) continue;
    const int ctr = static_cast<int>(std::strtoul(data.substr(2, 2).c_str(), nullptr, 16)) & 0x0F;
    auto it = last.find(id);
    if (it != last.end()) {
      const int d = (ctr - it->second + 16) % 16;
      if (d > 1) s.gaps[id] += static_cast<uint64_t>(d - 1);
    }
    last[id] = ctr;
  }
  return s;
}

SolverHeap read_solver_heap(const fs::path& daemon_log) {
  SolverHeap h;
  std::ifstream in(daemon_log);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("solver heap hooked") != std::string::npos) h.hooked = true;
    if (line.find("solver heap: system (no hook)") != std::string::npos) h.unhooked = true;
    unsigned long long served = 0, fallbacks = 0;
    int arenas = 0;
    const auto at = line.find("solver heap: ");
    if (at != std::string::npos &&
        std::sscanf(line.c_str() + at, "solver heap: %llu requests served by %d arenas, %llu fell back",
                    &served, &arenas, &fallbacks) == 3) {
      h.reported = true;
      h.served = served;
      h.arenas = arenas;
      h.fallbacks = fallbacks;
    }
  }
  return h;
}

std::string solver_heap_problem(const SolverHeap& h, bool mpc, bool wrapped) {
  if (h.fallbacks > 0)
    return "solver heap: " + std::to_string(h.fallbacks) + " of " +
           std::to_string(h.served + h.fallbacks) +
           " solver allocations fell back to the system heap (an MPC's arena is too small)";
  if (mpc && h.hooked && !wrapped && (!h.reported || h.served == 0))
    return h.reported ? "solver heap: hooked, but the arenas served no request (a solve ran "
                        "outside its ArenaScope?)"
                      : "solver heap: hooked, but stickslipd reported no arena at exit";
  return {};
}

namespace {
// Adds the key=value words of line from `at` on to m, keys prefixed.
void add_counters(const std::string& line, std::size_t at, const std::string& prefix,
                  std::map<std::string, uint64_t>& m) {
  std::istringstream w(line.substr(at));
  std::string kv;
  while (w >> kv) {
    const auto eq = kv.find('=');
    if (eq != std::string::npos) m[prefix + kv.substr(0, eq)] += std::strtoull(kv.c_str() + eq + 1, nullptr, 10);
  }
}
}  // namespace

std::map<std::string, uint64_t> daemon_counters(const std::vector<fs::path>& logs) {
  std::map<std::string, uint64_t> m;
  for (const auto& p : logs) {
    std::ifstream in(p);
    std::string line;
    while (std::getline(in, line)) {
      const std::size_t at = line.find("; bus ");
      if (at != std::string::npos)
        add_counters(line, at + 6, "", m);
      else if (line.rfind("stickslipd: socket ", 0) == 0)
        add_counters(line, 19, "socket.", m);
    }
  }
  return m;
}

}  // namespace stickslip::hil
