#pragma once
// Loading a Model from the [string], [bit], [wall] and [top_drive] tables of a config file.
// Validation is complete before anything is built: a half-valid config builds nothing.
#include <filesystem>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/plant/model.hpp"

namespace stickslip::plant {

struct SimOptions {
  double rtol = 1e-6;
  double atol_speed = 1e-6;  // [rad/s]
  double atol_twist = 1e-8;  // [rad]
  double output_step = 0.01; // [s]
  long max_steps = 20000;    // internal steps per output step
};

Model load_model(const ConfigTable& root);
SimOptions load_sim_options(const ConfigTable& root);

// Canonical text of everything that defines the plant (for the artifact's config hash).
std::string canonical_model_text(const Model& m);

}  // namespace stickslip::plant
