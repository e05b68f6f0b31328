#pragma once
// A 3-element string with an ideal drive, written exactly as a 6-state ReducedModel: small
// enough for gradient checks and allocation counts without a commissioning artifact.
#include "stickslip/control/full_order.hpp"

namespace stickslip::control::test {

inline plant::Model small_plant() {
  plant::Model m;
  m.name = "small";
  m.k = {2000, 2000, 8000};
  m.j = {40, 40, 60};
  m.c = {50, 50, 200};
  m.v = {0, 0, 0};
  m.section = {0, 0, 0};
  m.impedance = 300;
  m.nominal.bit.mu = 0.1;
  m.nominal.bit.normal = 16000;
  m.nominal.bit.radius = 0.1;
  m.nominal.bit.omega0 = 0.55;
  m.nominal.bit.p = 1.5;
  m.nominal.bit.D = -0.28;
  m.nominal.bit.omega1 = 31.4;
  return m;
}

inline model::ReducedModel small_model() { return full_order_model(small_plant(), 7.0); }

// A residualized-like model: the small string with non-zero du (channel speed on u), e_bit and
// g_torque, the terms balanced residualization produces (committed thesis artifact: e_bit = du =
// 0.0576, g_torque = 0.036). Controller-side evaluations must match model:: exactly.
inline model::ReducedModel residualized_small_model() {
  auto m = small_model();
  m.channels[0].du = 0.0576;
  m.channels[0].g_torque = 0.036;
  m.e_bit = 0.0576;
  return m;
}

}  // namespace stickslip::control::test
