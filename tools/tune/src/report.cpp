// What `stickslip tune` writes (tune.hpp): the tuned controllers TOML and the report.
#include <cstdio>
#include <sstream>

#include "stickslip/common/error.hpp"
#include "stickslip/eval/trace_io.hpp"
#include "stickslip/tune/tune.hpp"

namespace stickslip::tune {

namespace {

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

// "key = ..." at the start of a line (after blanks).
bool is_key(const std::string& line, const std::string& key) {
  const std::string t = trim(line);
  if (t.compare(0, key.size(), key) != 0) return false;
  const std::string rest = trim(t.substr(key.size()));
  return !rest.empty() && rest[0] == '=';
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  std::string s = b;
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";  // a TOML float, not an integer
  return s;
}

}  // namespace

std::string tuned_toml(const std::string& text, const TuneResult& r) {
  std::vector<std::pair<std::string, std::string>> kv;
  for (std::size_t i = 0; i < r.space.params.size(); ++i)
    kv.emplace_back(r.space.params[i].key, num(r.best.x[i]));
  if (r.space.controller == "softspeed")
    kv.emplace_back("estimate_period", r.best.estimate_period ? "true" : "false");
  std::istringstream in(text);
  std::ostringstream out;
  std::vector<bool> done(kv.size(), false);
  bool inside = false, found = false;
  auto flush_missing = [&] {
    for (std::size_t i = 0; i < kv.size(); ++i)
      if (!done[i]) {
        out << kv[i].first << " = " << kv[i].second << "   # set by stickslip tune\n";
        done[i] = true;
      }
  };
  for (std::string line; std::getline(in, line);) {
    const std::string t = trim(line);
    if (!t.empty() && t[0] == '[') {
      if (inside) flush_missing();
      inside = t == "[" + r.space.section + "]";
      found = found || inside;
      out << line << "\n";
      continue;
    }
    bool replaced = false;
    if (inside)
      for (std::size_t i = 0; i < kv.size(); ++i)
        if (is_key(line, kv[i].first)) {
          const std::string old = trim(trim(line).substr(trim(line).find('=') + 1));
          out << kv[i].first << " = " << kv[i].second << "   # stickslip tune (shipped: "
              << trim(old.substr(0, old.find('#'))) << ")\n";
          done[i] = replaced = true;
        }
    if (!replaced) out << line << "\n";
  }
  if (inside) flush_missing();
  if (!found)
    throw InputError("--controllers", "has no [" + r.space.section + "] table to put the tuned " +
                                          r.space.controller + " settings in");
  return out.str();
}

std::string report_markdown(const TuneOptions& o, const TuneResult& r) {
  std::ostringstream m;
  m << "# `stickslip tune " << o.controller << "`\n\n";
  m << "Well `" << o.config << "`, controllers `" << o.controllers << "`. Timing: in-process "
    << "(eval's closed loop), loop delay " << 1e3 * (o.sensor_delay + o.actuation_delay)
    << " ms; machine: " << o.host << ". " << r.history.size() << " evaluations of "
    << r.start_runs.size() << " runs each (NLopt GN_DIRECT_L " << o.global_evals
    << ", then LN_BOBYQA " << o.local_evals;
  if (o.controller == "softspeed") m << ", for the period fixed and estimated online";
  m << ").\n\nObjective, summed over the runs: the settle time if the run settles, else the time "
       "left in the run + 5 min(SSI, 2).\n\n";
  m << "| parameter | box | shipped | tuned |\n|---|---|---|---|\n";
  for (std::size_t i = 0; i < r.space.params.size(); ++i) {
    const auto& p = r.space.params[i];
    char line[256];
    std::snprintf(line, sizeof line, "| %s | %.4g – %.4g | %.4g | %.4g |\n", p.key.c_str(), p.lo, p.hi,
                  r.start.x[i], r.best.x[i]);
    m << line;
  }
  if (o.controller == "softspeed")
    m << "| estimate_period | false, true | " << (r.start.estimate_period ? "true" : "false")
      << " | " << (r.best.estimate_period ? "true" : "false") << " |\n";
  m << "\n| scenario | slew | shipped settle s | SSI | tuned settle s | SSI | overshoot % |\n"
       "|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < r.best_runs.size() && i < r.start_runs.size(); ++i) {
    const auto& a = r.start_runs[i];
    const auto& b = r.best_runs[i];
    char line[256];
    std::snprintf(line, sizeof line, "| %s | %g | %s | %.3f | %s | %.3f | %s |\n", a.scenario.c_str(),
                  a.slew, eval::format_settle(a.kpi.settle).c_str(), a.kpi.ssi,
                  eval::format_settle(b.kpi.settle).c_str(), b.kpi.ssi,
                  b.kpi.overshoot_percent < 0 ? "-" : std::to_string(b.kpi.overshoot_percent).substr(0, 5).c_str());
    m << line;
  }
  char costs[128];
  std::snprintf(costs, sizeof costs, "\nObjective: shipped %.3f, tuned %.3f.\n", r.start.cost, r.best.cost);
  m << costs;
  return m.str();
}

}  // namespace stickslip::tune
