#pragma once
// Wall-friction channels of a reduced model merged where their speeds agree.
//
// A deviated well gives one friction channel per element in wall contact (23 on deviated-3000m),
// and the NMPC evaluates every channel's law at every RK4 stage: the channels, not the order,
// set its solve time there. Neighbouring elements of a low-order model turn at nearly the same
// speed (their speed maps cy differ by 5-10 % per element), and two channels with one speed map
// and one law shape are exactly one channel of the summed torque:
//   E_i T_i(v) + E_j T_j(v) = E_m T_m(v),  T_m = (s_i + s_j) f(v),  E_m = (s_i E_i + s_j E_j) / (s_i + s_j)
// with s the law's scale mu N r. Channels are merged in runs along the string while every
// member's speed map [cy, du, dy] stays within `tol` (relative, Euclidean) of the run's
// scale-weighted mean; the bit channel (0) is never merged. The merged model is what
// commissioning then validates.
#include "stickslip/model/reduced_model.hpp"

namespace stickslip::reduction {

// Merges in place; returns the number of channels removed. tol <= 0: nothing merged.
int merge_wall_channels(model::ReducedModel& rm, double tol);

}  // namespace stickslip::reduction
