#pragma once
// The well stickslipd runs for, from its command line (`stickslipd --well W --artifact DIR`;
// `stickslip hil/soak/faults` pass the same): the well file the user wrote, the directory
// `stickslip commission W --out DIR` made from it, and what is derived from the two: the
// controllers' settings, the default law and the speed guard's baseline (docs/daemon.md
// "Bring up a well"). stickslipd.toml holds the rig and daemon settings only.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "stickslip/model/artifact.hpp"
#include "stickslip/plant/model.hpp"

namespace stickslip::daemon {

struct WellInputs {
  std::filesystem::path well;         // the well file (config/deviated-3000m.toml)
  std::filesystem::path artifact;     // its commissioning directory (or the reduced_model.toml in it)
  std::filesystem::path controllers;  // overrides the artifact's controllers ("": none given)
  // No reduced model (a well commissioning refused): the laws only, no artifact read.
  bool no_model = false;
};

// Files commissioning writes into the artifact directory beside the reduced model
// (tools/stickslip/cmd_commission.cpp): every controller's settings for the well with
// [controller] default_law, and the closed-loop record whose "searches" hold each tuned
// controller's main-set objective.
inline constexpr const char* kArtifactControllers = "controllers.toml";
inline constexpr const char* kClosedLoopJson = "closed_loop.json";

// The laws the speed guard may hand over to: run in the tick, never an optimizer (what it leaves).
const std::vector<std::string>& guard_laws();

// The artifact's directory: `artifact` itself, or the directory of the file it names.
std::filesystem::path artifact_dir(const WellInputs& w);

// `stickslip commission WELL --out DIR`: what makes (or remakes) the artifact, for messages.
std::string commission_command(const WellInputs& w);

// Which controllers file, and why that one (logged at start).
struct ControllersSource {
  std::filesystem::path file;
  std::string why;
};
// `controllers` if given; else the artifact's controllers.toml (the well's controllers, tuned
// and proven in closed loop by commissioning); else `fallback` (config/controllers.toml),
// derived for the well.
ControllersSource controllers_source(const WellInputs& w, const std::filesystem::path& fallback);

// The well's best tuned baseline the guard can run: of closed_loop.json's "searches", the
// guard law (guard_laws) with the lowest objective_tuned. None without the file or such a
// search (an artifact made with --no-closed-loop); a file that does not parse is refused.
struct TunedBaseline {
  std::string law;
  double objective = 0;
  std::filesystem::path file;
};
std::optional<TunedBaseline> best_tuned_baseline(const std::filesystem::path& artifact_dir);

// The artifact's reduced model, checked against the well as it is now (config hash). A
// missing, unreadable or stale artifact is refused naming the command that makes it.
model::Artifact load_well_artifact(const WellInputs& w, const plant::Model& well);

}  // namespace stickslip::daemon
