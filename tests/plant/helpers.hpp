#pragma once
#include <string>
#include <vector>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/simulator.hpp"

namespace stickslip::test {

plant::Model model_from_text(const std::string& toml);
plant::Model preset(const std::string& name);  // config/<name>.toml
plant::SimOptions preset_options(const std::string& name);

// Bit speed every 10 ms of a run with the top drive at `omega` from t = 0, string at rest.
std::vector<double> bit_speed_from_rest(const plant::Model& m, const plant::SimOptions& o,
                                        double omega, double duration);

}  // namespace stickslip::test
