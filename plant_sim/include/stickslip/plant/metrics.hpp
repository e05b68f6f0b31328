#pragma once
// Figures of merit for bit-speed traces: the stick-slip index and the oscillation period.
#include <span>

namespace stickslip::plant {

// SSI = (max - min) / (2 mean) of the samples; >= 0.9 full stick-slip, <= 0.05 steady.
double stick_slip_index(std::span<const double> w);

// Mean period [s] between upward crossings of the mean, samples dt apart; 0 if fewer than two.
double oscillation_period(std::span<const double> w, double dt);

// Fraction of samples with |w| below `eps` (time the bit is stuck).
double stuck_fraction(std::span<const double> w, double eps = 0.05);

}  // namespace stickslip::plant
