#include "helpers.hpp"

namespace stickslip::test {

plant::Model model_from_text(const std::string& toml) {
  return plant::load_model(ConfigDoc::parse(toml, "test.toml").root());
}

static std::string preset_path(const std::string& name) {
  return std::string(STICKSLIP_SOURCE_DIR) + "/config/" + name + ".toml";
}

plant::Model preset(const std::string& name) {
  return plant::load_model(ConfigDoc::load(preset_path(name)).root());
}

plant::SimOptions preset_options(const std::string& name) {
  return plant::load_sim_options(ConfigDoc::load(preset_path(name)).root());
}

std::vector<double> bit_speed_from_rest(const plant::Model& m, const plant::SimOptions& o,
                                        double omega, double duration) {
  plant::Simulator sim(m, o);
  sim.reset(std::vector<double>(sim.size(), 0.0), omega);
  std::vector<double> w;
  const long n = std::lround(duration / 0.01);
  for (long k = 0; k < n; ++k) {
    if (sim.step(0.01, omega) != plant::SimStatus::Ok) break;
    w.push_back(sim.outputs().bit_speed);
  }
  return w;
}

}  // namespace stickslip::test
