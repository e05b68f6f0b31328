#pragma once
// stickslipd's models over bit depth: the single artifact (one model, as before banks), or the
// members of a model bank (model/bank.hpp), each checked against the well config moved to its
// depth (plant::well_at_depth). The tick picks a member for the bit depth the driller panel
// reports (DrillerCommand BitDepth) with choose_model().
#include <vector>

#include "stickslip/daemon/config.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/plant/depth.hpp"
#include "stickslip/plant/model.hpp"

namespace stickslip::daemon {

// What the tick knows of the models: constant after start-up.
struct BankModels {
  std::vector<double> depths;   // bit depth of each model [m], ascending
  std::vector<double> periods;  // each model's first torsional (fixed-top) period [s]
  int own = 0;                  // the member at the well config's own depth
  double torque_hysteresis = 0; // of the mismatch monitor's torque crossings [N m] (0.05 Z)
  int size() const { return static_cast<int>(depths.size()); }
};

struct LoadedModels {
  std::vector<model::Artifact> artifacts;  // [own] is `own` below, as loaded by the caller
  BankModels models;
};

// own: the artifact loaded from cfg.artifact (checked against `well`). Without a bank, it is
// the only model. `at` moves the well to a member's depth (plant::well_at_depth of the well
// config; null: the VerticalWell of `well`). Throws InputError naming the member's file or
// bank.toml.
LoadedModels load_models(const DaemonConfig& cfg, const plant::Model& well, model::Artifact own,
                         const plant::WellAtDepth* at = nullptr);

// The model for bit_depth: the current one unless another is nearer by more than
// hysteresis * (their spacing); bit_depth <= 0 (not reported): the current one.
int choose_model(const BankModels& b, int current, double bit_depth, double hysteresis) noexcept;

}  // namespace stickslip::daemon
