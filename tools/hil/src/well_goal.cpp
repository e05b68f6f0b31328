#include "stickslip/hil/well_goal.hpp"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "stickslip/daemon/well_inputs.hpp"

namespace stickslip::hil {

namespace {
std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}
}  // namespace

WellGoal well_goal(const std::filesystem::path& artifact_dir, double t1) {
  WellGoal g;
  g.law_why = "no closed-loop record in the artifact (commissioned with --no-closed-loop): the shipped default";
  double cure = -1;
  std::ifstream in;
  if (!artifact_dir.empty()) in.open(artifact_dir / daemon::kClosedLoopJson);  // "": no artifact
  const auto j = in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
  if (in && !j.is_discarded()) {
    g.law = j.value("default_law", g.law);
    g.law_why = j.value("default_reason", std::string("the artifact's closed-loop record"));
    for (const auto& r : j.value("runs", nlohmann::json::array()))
      if (r.value("set", "") == "main" && r.value("scenario", "") == "cure" &&
          r.value("controller", "") == g.law && r.value("tuned", false) && r.value("settle", -1.0) > 0)
        cure = r.value("settle", -1.0);
  }
  g.seconds = 2 * t1;
  g.why = "2 T1 = " + fmt(2 * t1) + " s";
  if (cure > 0) {
    g.why = "max(2 T1 = " + fmt(2 * t1) + " s, 1.5 x the in-process cure commissioning measured for " +
            g.law + ", " + fmt(cure) + " s)";
    g.seconds = std::max(g.seconds, 1.5 * cure);
  } else {
    g.why += " (no closed-loop cure in the artifact)";
  }
  return g;
}

}  // namespace stickslip::hil
