// What `stickslip tune` writes (tune.hpp): the tuned controllers TOML and the report.
#include <algorithm>
#include <cmath>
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

namespace {

// One tuned key: its table, its name and its TOML value.
struct Entry {
  std::string section, key, value;
  bool done = false;
};

// The keys to write: each parameter in its table; the linear MPC's moves and block as its
// blocks array; SoftSpeed's period switch.
std::vector<Entry> tuned_entries(const TuneResult& r) {
  std::vector<Entry> e;
  double moves = 0, block = 0;
  for (std::size_t i = 0; i < r.space.params.size(); ++i) {
    const auto& p = r.space.params[i];
    const double v = r.best.x[i];
    if (r.space.controller == "linear-mpc" && (p.key == "moves" || p.key == "block")) {
      (p.key == "moves" ? moves : block) = v;
      continue;
    }
    e.push_back({p.section.empty() ? r.space.section : p.section, p.key, num(v)});
  }
  if (moves >= 1 && block > 0) {
    std::string b = "[";
    for (long k = 0; k < std::lround(moves); ++k) b += (k ? ", " : "") + num(block);
    e.push_back({r.space.section, "blocks", b + "]"});
  }
  if (r.space.controller == "softspeed")
    e.push_back({r.space.section, "estimate_period", r.best.estimate_period ? "true" : "false"});
  return e;
}

}  // namespace

std::string tuned_toml(const std::string& text, const TuneResult& r) {
  std::vector<Entry> kv = tuned_entries(r);
  std::istringstream in(text);
  std::ostringstream out;
  std::string section;  // the table the line is in
  bool found = false;
  auto flush_missing = [&] {
    for (auto& e : kv)
      if (!e.done && e.section == section) {
        out << e.key << " = " << e.value << "   # set by stickslip tune\n";
        e.done = true;
      }
  };
  for (std::string line; std::getline(in, line);) {
    const std::string t = trim(line);
    if (!t.empty() && t[0] == '[') {
      flush_missing();
      section = t.substr(1, t.find(']') - 1);
      found = found || section == r.space.section;
      out << line << "\n";
      continue;
    }
    bool replaced = false;
    for (auto& e : kv)
      if (e.section == section && !e.done && is_key(line, e.key)) {
        const std::string old = trim(trim(line).substr(trim(line).find('=') + 1));
        out << e.key << " = " << e.value << "   # stickslip tune (shipped: "
            << trim(old.substr(0, old.find('#'))) << ")\n";
        e.done = replaced = true;
      }
    if (!replaced) out << line << "\n";
  }
  flush_missing();
  if (!found)
    throw InputError("--controllers", "has no [" + r.space.section + "] table to put the tuned " +
                                          r.space.controller + " settings in");
  // Tables the file did not have (the linear MPC's [linear_estimator]): appended.
  for (auto& e : kv)
    if (!e.done) {
      section = e.section;
      out << "\n[" << section << "]   # set by stickslip tune\n";
      flush_missing();
    }
  return out.str();
}

namespace {
std::string toml_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) o += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return o + "\"";
}
}  // namespace

std::string tuned_layer(const ConfigDoc& started_from, const std::string& base, const TuneResult& r) {
  // The tuned keys' tables with the values they replace, as tuned_toml's input: it writes each
  // tuned value over its old one ("shipped: ...") and adds the keys the settings did not give.
  const std::vector<Entry> kv = tuned_entries(r);
  std::vector<std::string> tables{r.space.section};
  for (const Entry& e : kv)
    if (std::find(tables.begin(), tables.end(), e.section) == tables.end()) tables.push_back(e.section);
  std::ostringstream in;
  in << "# `stickslip tune " << r.space.controller << "`: " << base
     << " with the tuned keys below over it\n# (docs/controllers.md, \"Settings\": layered files)\n"
     << "base = " << toml_string(base) << "\n";
  const ConfigTable root = started_from.root();
  for (const std::string& t : tables) {
    in << "\n[" << t << "]\n";
    const auto given = root.table(t);
    for (const Entry& e : kv)
      if (e.section == t && given)
        if (const auto v = given->value_text(e.key)) in << e.key << " = " << *v << "\n";
  }
  return tuned_toml(in.str(), r);
}

std::string report_markdown(const TuneOptions& o, const TuneResult& r) {
  std::ostringstream m;
  m << "# `stickslip tune " << o.controller << "`\n\n";
  m << "Well `" << o.config << "`, controllers `" << o.controllers << "`";
  if (!o.artifact.empty()) m << ", artifact `" << o.artifact << "`";
  m << ". Timing: in-process "
    << "(eval's closed loop), loop delay " << 1e3 * (o.sensor_delay + o.actuation_delay)
    << " ms; machine: " << o.host << ". " << r.history.size() << " evaluations of "
    << r.start_runs.size() << " runs each (NLopt GN_DIRECT_L " << o.global_evals
    << ", then LN_BOBYQA " << o.local_evals;
  if (o.controller == "softspeed") m << ", for the period fixed and estimated online";
  m << "; " << static_cast<long>(std::lround(r.seconds)) << " s wall";
  if (!o.keep.empty()) {
    m << "; kept at the shipped values:";
    for (const auto& k : o.keep) m << " " << k;
  }
  m << ").\n\nObjective, summed over the runs: the settle time if the run settles, else the time "
       "left in the run + 5 min(SSI, 2).\n\n";
  m << "| parameter | box | shipped | tuned |\n|---|---|---|---|\n";
  for (std::size_t i = 0; i < r.space.params.size(); ++i) {
    const auto& p = r.space.params[i];
    char line[256];
    const std::string name = p.section.empty() ? p.key : p.section + "." + p.key;
    std::snprintf(line, sizeof line, "| %s | %.4g – %.4g%s | %.4g | %.4g |\n", name.c_str(), p.lo,
                  p.hi, p.log ? " (log)" : p.integer ? " (integer)" : "", r.start.x[i], r.best.x[i]);
    m << line;
  }
  if (o.controller == "softspeed")
    m << "| estimate_period | false, true | " << (r.start.estimate_period ? "true" : "false")
      << " | " << (r.best.estimate_period ? "true" : "false") << " |\n";
  const bool est = !r.start_runs.empty() && r.start_runs[0].kpi.est_rms >= 0;
  m << "\n| scenario | slew | shipped settle s | SSI | tuned settle s | SSI | overshoot %"
    << (est ? " | est RMS shipped / tuned rad/s" : "") << " |\n|---|---|---|---|---|---|---|"
    << (est ? "---|" : "") << "\n";
  for (std::size_t i = 0; i < r.best_runs.size() && i < r.start_runs.size(); ++i) {
    const auto& a = r.start_runs[i];
    const auto& b = r.best_runs[i];
    char line[256];
    std::snprintf(line, sizeof line, "| %s | %g | %s | %.3f | %s | %.3f | %s", a.scenario.c_str(),
                  a.slew, eval::format_settle(a.kpi.settle).c_str(), a.kpi.ssi,
                  eval::format_settle(b.kpi.settle).c_str(), b.kpi.ssi,
                  b.kpi.overshoot_percent < 0 ? "-" : std::to_string(b.kpi.overshoot_percent).substr(0, 5).c_str());
    m << line;
    if (est) {
      std::snprintf(line, sizeof line, " | %.3f / %.3f", a.kpi.est_rms, b.kpi.est_rms);
      m << line;
    }
    m << " |\n";
  }
  char costs[128];
  std::snprintf(costs, sizeof costs, "\nObjective: shipped %.3f, tuned %.3f.\n", r.start.cost, r.best.cost);
  m << costs;
  return m.str();
}

}  // namespace stickslip::tune
