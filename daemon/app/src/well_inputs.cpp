#include "stickslip/daemon/well_inputs.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "stickslip/common/error.hpp"

namespace stickslip::daemon {
namespace fs = std::filesystem;

const std::vector<std::string>& guard_laws() {
  static const std::vector<std::string> laws{"softspeed", "impedance", "stiff-pi"};
  return laws;
}

fs::path artifact_dir(const WellInputs& w) {
  return fs::is_regular_file(w.artifact) ? w.artifact.parent_path() : w.artifact;
}

std::string commission_command(const WellInputs& w) {
  return "`stickslip commission " + w.well.string() + " --out " + artifact_dir(w).string() + "`";
}

ControllersSource controllers_source(const WellInputs& w, const fs::path& fallback) {
  if (!w.controllers.empty()) return {w.controllers, "given (--controllers), derived for the well"};
  if (w.no_model) return {fallback, "derived for the well (--no-model: no artifact to take them from)"};
  const fs::path own = artifact_dir(w) / kArtifactControllers;
  if (fs::is_regular_file(own))
    return {own, "the artifact's: tuned for the well and proven in closed loop by commissioning"};
  return {fallback, "derived for the well (the artifact has no " + std::string(kArtifactControllers) +
                        ": commissioned with --no-closed-loop, or before the closed-loop stage)"};
}

std::optional<TunedBaseline> best_tuned_baseline(const fs::path& dir) {
  const fs::path file = dir / kClosedLoopJson;
  if (!fs::is_regular_file(file)) return std::nullopt;
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, false);
  if (j.is_discarded() || !j.is_object())
    throw InputError(file.string(), "is not JSON (rerun `stickslip commission`)");
  const auto searches = j.find("searches");
  if (searches == j.end() || !searches->is_array())
    throw InputError(file.string(), "has no \"searches\" list (rerun `stickslip commission`)");
  std::optional<TunedBaseline> best;
  for (const nlohmann::json& s : *searches) {
    const auto c = s.find("controller"), o = s.find("objective_tuned");
    if (c == s.end() || !c->is_string() || o == s.end() || !o->is_number()) continue;
    const std::string law = c->get<std::string>();
    const auto& laws = guard_laws();
    if (std::find(laws.begin(), laws.end(), law) == laws.end()) continue;
    const double objective = o->get<double>();
    if (!best || objective < best->objective) best = TunedBaseline{law, objective, file};
  }
  return best;
}

model::Artifact load_well_artifact(const WellInputs& w, const plant::Model& well) {
  const fs::path file = fs::is_directory(w.artifact) ? w.artifact / model::kArtifactFileName : w.artifact;
  const std::string hash = model::config_hash(well);
  if (!fs::exists(file))
    throw InputError(file.string(), "no commissioning artifact for " + w.well.string() + "; run " +
                                        commission_command(w));
  try {
    return model::load_artifact(file, hash);
  } catch (const InputError& e) {
    throw InputError(file.string(), std::string(e.what()) + " (not the artifact of " +
                                        w.well.string() + " as it is now, config hash " + hash +
                                        "; run " + commission_command(w) + ")");
  }
}

}  // namespace stickslip::daemon
