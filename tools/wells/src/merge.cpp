// `stickslip wells merge DIR`: the per-well results into one table (campaign.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "stickslip/common/atomic_file.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/wells/campaign.hpp"

namespace stickslip::wells {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

constexpr double kTick = 0.02;  // s: the control period; a tie within it
const char* const kBaselines[] = {"stiff-pi", "softspeed", "impedance", "linear-mpc"};

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
std::string settle(double s) { return s >= 0 ? fmt("%.2f", s) : "never"; }

Json read(const fs::path& p) {
  std::ifstream in(p);
  try {
    return Json::parse(in);
  } catch (const Json::exception& e) {
    throw InputError(p.string(), std::string("not valid JSON: ") + e.what());
  }
}

const Json* run_of(const Json& r, const std::string& scenario, const std::string& controller) {
  if (!r.contains("eval")) return nullptr;
  for (const Json& x : r["eval"]["runs"])
    if (x["scenario"] == scenario && x["controller"] == controller && x["slew"] == 10.0) return &x;
  return nullptr;
}

double settle_of(const Json& r, const std::string& scenario, const std::string& controller) {
  const Json* x = run_of(r, scenario, controller);
  return x ? (*x)["settle_s"].get<double>() : -2.0;  // -2: not run
}

// The floor's cure at 10 rad/s^2 from the well's floor.json (`stickslip floor --json`), or -1.
double floor_cure(const fs::path& dir) {
  const fs::path p = dir / "floor.json";
  if (!fs::exists(p)) return -1;
  const Json f = read(p);
  for (const Json& c : f.value("cases", Json::array()))
    if (c.value("scenario", "") == "cure" && c.value("slew", 0.0) == 10.0) return c.value("floor_settle_s", -1.0);
  return -1;
}

struct Row {
  Json r;
  double floor = -1;
  std::vector<std::string> misses;  // the NMPC's, this well
};

std::string ratio(double a, double b) { return a >= 0 && b > 0 ? fmt("%.2f", a / b) : "–"; }

// The NMPC against the goals it can be judged on without the floor: it cures, no slower than
// the best baseline (a tie within one tick), never stops the string (error < 50 % in every run).
void judge(Row& w) {
  const Json& r = w.r;
  if (!r["commissioning"]["accepted"].get<bool>()) return;
  const double nmpc = settle_of(r, "cure", "nmpc");
  if (nmpc < 0) w.misses.push_back("NMPC cure never settles");
  double best = -1;
  std::string who;
  for (const char* b : kBaselines) {
    const double s = settle_of(r, "cure", b);
    if (s >= 0 && (best < 0 || s < best)) best = s, who = b;
  }
  const Json errors = r["eval"].value("errors", Json::object());
  for (const auto& [c, e] : errors.items())
    w.misses.push_back(std::string(c == "nmpc" ? "the NMPC" : c) + " could not be evaluated: " + e.get<std::string>());
  if (best >= 0 && (nmpc < 0 || nmpc > best + kTick))
    w.misses.push_back("cure: " + who + " " + settle(best) + " s beats the NMPC's " + settle(nmpc) +
                       (nmpc >= 0 ? " s" : ""));
  for (const Json& x : r["eval"]["runs"])
    if (x["controller"] == "nmpc" && x["sse_percent"].get<double>() >= 50.0)
      w.misses.push_back("NMPC bit-speed error " + fmt("%.0f", x["sse_percent"].get<double>()) + " % in " +
                         x["scenario"].get<std::string>() + ": the string stopped or ran away");
}

void table(std::ostringstream& o, const std::vector<Row>& rows) {
  o << "| seed | shape | md m | hole | rig | states | T1 s | cure target rad/s | commissioning | NMPC cure s | cure/T1 | cure/floor |";
  for (const char* b : kBaselines) o << " " << b << " cure s |";
  o << " best baseline, its cure/T1 | NMPC steps (s) | NMPC max error % | NMPC guard trips |\n|";
  for (int i = 0; i < 20; ++i) o << "---|";
  o << "\n";
  for (const Row& w : rows) {
    const Json& r = w.r;
    o << "| " << r["seed"] << " | " << r["shape"].get<std::string>() << " | " << fmt("%.0f", r["length_m"].get<double>())
      << " | " << r["hole"].get<std::string>() << " | " << r["rig"].get<std::string>() << " | " << r["states"] << " | "
      << fmt("%.2f", r["t1_s"].get<double>()) << " | " << fmt("%g", r.value("cure_target", 0.0)) << " | ";
    if (!r["commissioning"]["accepted"].get<bool>()) {
      const std::string cause = r["commissioning"].value("cause", "");
      o << "refused: " << (cause.empty() ? "**no stated physical cause**" : cause) << " |";
      for (int i = 0; i < 11; ++i) o << " – |";  // NMPC cure .. NMPC guard trips
      o << "\n";
      continue;
    }
    const double t1 = r["t1_s"].get<double>(), nmpc = settle_of(r, "cure", "nmpc");
    o << "accepted, " << r["commissioning"]["order"] << " states | " << (nmpc >= -1 ? settle(nmpc) : "error") << " | " << ratio(nmpc, t1)
      << " | " << ratio(nmpc, w.floor) << " |";
    double best = -1;
    std::string who = "none cures";
    for (const char* b : kBaselines) {
      const double s = settle_of(r, "cure", b);
      o << " " << (s >= -1 ? settle(s) : "error") << " |";
      if (s >= 0 && (best < 0 || s < best)) best = s, who = b;
    }
    double worst = 0;
    long trips = 0;
    for (const Json& x : r["eval"]["runs"])
      if (x["controller"] == "nmpc") {
        worst = std::max(worst, x["sse_percent"].get<double>());
        trips += x.value("guard_trips", 0L);
      }
    std::string steps;
    for (const Json& x : r["eval"]["runs"])
      if (x["controller"] == "nmpc" && x["scenario"].get<std::string>().rfind("step", 0) == 0)
        steps += (steps.empty() ? "" : ", ") + x["scenario"].get<std::string>().substr(5) + ": " +
                 settle(x["settle_s"].get<double>());
    o << " " << who << (best >= 0 ? " " + ratio(best, t1) : std::string()) << " | " << steps << " | "
      << fmt("%.1f", worst) << " | " << trips << " |\n";
  }
}

// The wells by survey shape: what commissioning and the NMPC did on each, and cure/T1's median.
void summary(std::ostringstream& o, const std::vector<Row>& rows) {
  const std::vector<std::string> shapes{"vertical", "J", "S", "horizontal"};
  struct Count {
    int wells = 0, accepted = 0, cured = 0, no_slower = 0, stopped = 0, tripped = 0;
  };
  std::vector<Count> c(shapes.size() + 1);
  std::vector<double> per_t1;
  for (const Row& w : rows) {
    const auto it = std::find(shapes.begin(), shapes.end(), w.r["shape"].get<std::string>());
    const std::size_t k = static_cast<std::size_t>(it - shapes.begin());
    std::vector<std::size_t> into{shapes.size()};  // "all", and the shape's column if it has one
    if (k < shapes.size()) into.push_back(k);
    for (std::size_t i : into) {
      Count& x = c[i];
      ++x.wells;
      if (!w.r["commissioning"]["accepted"].get<bool>()) continue;
      ++x.accepted;
      x.cured += settle_of(w.r, "cure", "nmpc") >= 0;
      x.no_slower += std::none_of(w.misses.begin(), w.misses.end(),
                                  [](const std::string& m) { return m.rfind("cure:", 0) == 0; });
      double worst = 0;
      long trips = 0;
      for (const Json& r : w.r["eval"]["runs"])
        if (r["controller"] == "nmpc") {
          worst = std::max(worst, r["sse_percent"].get<double>());
          trips += r.value("guard_trips", 0L);
        }
      x.stopped += worst >= 50.0;
      x.tripped += trips > 0;
    }
    const double s = settle_of(w.r, "cure", "nmpc"), t1 = w.r.value("t1_s", 0.0);
    if (s >= 0 && t1 > 0) per_t1.push_back(s / t1);
  }
  o << "| | vertical | J | S | horizontal | all |\n|---|---|---|---|---|---|\n";
  const auto line = [&](const char* name, int Count::*f) {
    o << "| " << name << " |";
    for (const Count& x : c) o << " " << x.*f << " |";
    o << "\n";
  };
  line("wells", &Count::wells);
  line("commissioning accepted", &Count::accepted);
  line("NMPC cures", &Count::cured);
  line("NMPC no slower than the best baseline in the cure (one 20 ms tick)", &Count::no_slower);
  line("NMPC stops the string (bit-speed error >= 50 % in a run)", &Count::stopped);
  line("the speed guard trips on the NMPC (eval's count)", &Count::tripped);
  if (!per_t1.empty()) {
    std::sort(per_t1.begin(), per_t1.end());
    o << "\nNMPC cure/T1: median " << fmt("%.2f", per_t1[per_t1.size() / 2]) << " (" << fmt("%.2f", per_t1.front())
      << "-" << fmt("%.2f", per_t1.back()) << ", " << per_t1.size() << " wells).\n";
  }
  o << "\n";
}

}  // namespace

std::string merge(const std::string& dir_text, const std::string& command) {
  const fs::path dir = dir_text;
  if (!fs::is_directory(dir)) throw InputError(dir_text, "not a directory");
  std::vector<Row> rows;
  std::vector<std::string> unfinished;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_directory()) continue;
    if (fs::exists(e.path() / "result.json"))
      rows.push_back({read(e.path() / "result.json"), floor_cure(e.path()), {}});
    else
      unfinished.push_back(e.path().filename().string());
  }
  if (rows.empty()) throw InputError(dir_text, "holds no */result.json (run the jobs first: DIR/jobs.txt)");
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.r["seed"] < b.r["seed"]; });
  std::sort(unfinished.begin(), unfinished.end());
  int accepted = 0, cured = 0, no_slower = 0, physical = 0, other = 0;
  for (Row& w : rows) {
    judge(w);
    if (!w.r["commissioning"]["accepted"].get<bool>()) {
      (w.r["commissioning"].value("cause", "").empty() ? other : physical)++;
      continue;
    }
    ++accepted;
    cured += settle_of(w.r, "cure", "nmpc") >= 0;
    no_slower += std::none_of(w.misses.begin(), w.misses.end(),
                              [](const std::string& m) { return m.rfind("cure:", 0) == 0; });
  }
  std::ostringstream o;
  const Json& first = rows.front().r;
  o << "# Generated wells: " << rows.size() << " wells\n\n"
    << "Made by `" << command << "`; per well `stickslip wells run` (generate, commission, "
    << (first.value("baselines_tuned", false)
            ? "commissioning's closed-loop stage: every controller tuned for the well, its main set"
            : "eval's main set, every controller as shipped (derived for the well)")
    << " for the well's targets (eval/well_targets.hpp) at 10 rad/s², MPC solve budget 0.1 s). Timing: "
    << (first.contains("eval") ? first["eval"]["timing"].get<std::string>() : std::string("in-process"))
    << "; machine: " << first.value("machine", std::string("not recorded")) << ".\n\n"
    << "Commissioning accepted " << accepted << ", refused " << physical << " for a stated physical cause and "
    << other << " without one. Of the accepted, the NMPC cures " << cured << " and is no slower than the best "
    << "baseline (within one 20 ms tick) in the cure on " << no_slower << ". cure/floor is filled where the "
    << "well's directory holds a floor.json (`stickslip floor`).\n\n";
  summary(o, rows);
  table(o, rows);
  o << "\n## Refused wells\n\n";
  bool any = false;
  for (const Row& w : rows)
    if (!w.r["commissioning"]["accepted"].get<bool>()) {
      any = true;
      const std::string cause = w.r["commissioning"].value("cause", "");
      o << "- seed " << w.r["seed"] << " (" << w.r["shape"].get<std::string>() << ", "
        << fmt("%.0f", w.r["length_m"].get<double>()) << " m): "
        << (cause.empty() ? "**not a stated physical cause**" : cause) << ". Commissioning said: "
        << w.r["commissioning"]["refusal"].get<std::string>() << "\n";
    }
  if (!any) o << "None.\n";
  o << "\n## Wells where the NMPC missed\n\n";
  any = false;
  for (const Row& w : rows)
    for (const std::string& m : w.misses) {
      any = true;
      o << "- seed " << w.r["seed"] << " (" << w.r["shape"].get<std::string>() << "): " << m << "\n";
    }
  if (!any) o << "None.\n";
  if (!unfinished.empty()) {
    o << "\n## Jobs without a result\n\n";
    for (const auto& u : unfinished) o << "- " << u << " (see " << u << "/log.txt)\n";
  }
  Json all = Json::array();
  for (const Row& w : rows) {
    Json j = w.r;
    j["floor_cure_s"] = w.floor;
    j["nmpc_misses"] = w.misses;
    all.push_back(j);
  }
  write_file_atomic(dir / "wells.md", o.str());
  write_file_atomic(dir / "wells.json", Json{{"command", command}, {"wells", all}, {"unfinished", unfinished}}.dump(1) + "\n");
  return o.str();
}

}  // namespace stickslip::wells
