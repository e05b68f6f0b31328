#pragma once
// What one evaluation of the NMPC's cost with its gradient costs, called alone and hot: the
// measure both `stickslip bench nmpc` (its "tail cost" baseline) and commissioning (the solve
// cost predicted per order, max_eval x this) take of a solve's unit of work. Offline only: it
// resets the controller and allocates.
#include "stickslip/control/nmpc.hpp"

namespace stickslip::control {

struct HotEvaluation {
  double speed = 7.0;  // [rad/s] the controller is reset at rest here; the plans start here
  int batches = 40;    // the fastest batch counts: a busy machine can only slow one down
  int pairs = 100;     // calls a batch: this many at each of two plans
};

// Resets `nm` at rest at h.speed and evaluates its cost with gradient at two plans in turn (all
// moves at speed, and 0.5 rad/s above), so that no call repeats the point just evaluated (that
// costs the backward sweep alone). Returns the fastest batch's wall time per call [s], NaN if a
// cost was not finite.
double hot_evaluation_seconds(Nmpc& nm, const HotEvaluation& h);

}  // namespace stickslip::control
