#include "stickslip/daemon/model_bank.hpp"

#include <cmath>
#include <numbers>

#include "stickslip/common/error.hpp"
#include "stickslip/model/bank.hpp"
#include "stickslip/plant/depth.hpp"
#include "stickslip/plant/linearize.hpp"

namespace stickslip::daemon {

namespace {
double first_period(const plant::Model& m) {
  const std::vector<double> f = plant::fixed_top_frequencies(m);
  return f.empty() || !(f[0] > 0) ? 0.0 : 2.0 * std::numbers::pi / f[0];
}
}  // namespace

LoadedModels load_models(const DaemonConfig& cfg, const plant::Model& well, model::Artifact own,
                         const plant::WellAtDepth* at) {
  LoadedModels out;
  out.models.torque_hysteresis = 0.05 * well.impedance;  // as SoftSpeed's period estimate
  if (cfg.bank.empty()) {
    out.models.depths = {well.string_length};
    out.models.periods = {first_period(well)};
    out.artifacts.push_back(std::move(own));
    return out;
  }
  const model::Bank bank = model::load_bank(cfg.bank, model::config_hash(well));
  const auto vertical = at ? nullptr : plant::well_at_depth(well);
  if (!at) at = vertical.get();
  bool have_own = false;
  for (const model::BankEntry& e : bank.models) {
    const plant::Model m = at->at(e.depth);
    const std::string file = model::member_path(cfg.bank, e).string();
    if (std::abs(m.string_length - e.depth) > 1e-6)
      throw InputError(file, "the bank's depth " + std::to_string(e.depth) +
                                 " m is not a whole number of elements of this well (" +
                                 std::to_string(m.string_length) + " m): re-run stickslip commission --depths");
    if (e.dir == ".") {
      out.models.own = out.models.size();
      out.artifacts.push_back(std::move(own));
      have_own = true;
    } else {
      try {
        out.artifacts.push_back(model::load_artifact(file, model::config_hash(m)));
      } catch (const InputError& err) {  // name the member: the bank has several
        throw InputError(file, std::string(err.what()) + " (bank member at " +
                                   std::to_string(e.depth) + " m)");
      }
    }
    out.models.depths.push_back(e.depth);
    out.models.periods.push_back(first_period(m));
  }
  if (!have_own)
    throw InputError((cfg.bank / model::kBankFileName).string(),
                     "no [[model]] with dir = \".\" (the member at the config's own depth)");
  return out;
}

int choose_model(const BankModels& b, int current, double d, double hysteresis) noexcept {
  const int n = b.size();
  if (n <= 1 || !(d > 0) || current < 0 || current >= n) return current;
  int best = current;
  for (int i = 0; i < n; ++i)
    if (std::abs(b.depths[i] - d) < std::abs(b.depths[best] - d)) best = i;
  if (best == current) return current;
  const double gap = std::abs(b.depths[best] - b.depths[current]);
  const double gain = std::abs(b.depths[current] - d) - std::abs(b.depths[best] - d);
  return gain > 2.0 * hysteresis * gap ? best : current;
}

}  // namespace stickslip::daemon
