#pragma once
// The full-order string written exactly in the reduced model's form (x' = A x + B u + E T(cy x)
// + f0), for an ideal speed-source drive without wall friction. Not a reduction: it is the
// reference internal model for tests (the NMPC with a perfect model) and a fallback for
// development before a commissioning artifact exists. 2n states, thesis order.
#include "stickslip/model/reduced_model.hpp"
#include "stickslip/plant/model.hpp"

namespace stickslip::control {

model::ReducedModel full_order_model(const plant::Model& m, double omega_op);

}  // namespace stickslip::control
