#pragma once
// The well a HIL, soak or fault run is for (`--well WELL [--artifact DIR] [--controllers FILE]`),
// passed to both daemons the same way: stickslipd --well --artifact [--controllers], plant_sim
// --well. The daemons' configs (--daemon-config, --plant-config) hold the rig settings only.
#include <filesystem>
#include <string>

#include "stickslip/daemon/well_inputs.hpp"

namespace stickslip::hil {

struct RigWell {
  std::string well;         // the well file
  std::string artifact;     // its commissioning directory ("": default_artifact)
  std::string controllers;  // overrides the artifact's controllers ("": none)
  bool no_model = false;    // a well commissioning refused: stickslipd --no-model, no artifact
  daemon::WellInputs inputs() const { return {well, artifact, controllers, no_model}; }
};

// out/commission/<the well's name> (its `name` key, else the file's stem): where
// `stickslip commission WELL --out out/commission/NAME` puts it.
std::filesystem::path default_artifact(const std::filesystem::path& well);

// The artifact's default filled in, and the artifact checked against the well as it is now
// (daemon::load_well_artifact): a missing or stale one is refused naming the command to run.
RigWell resolve_rig_well(RigWell w);

}  // namespace stickslip::hil
