#pragma once
// The thesis's smooth friction law (section 3.3):
//   T(w) = mu*N*r * ( w/sqrt(w^2+W0^2) + p*W0*w/(w^2+W0^2) ) - D*w*(w/W1 - 1)
// Coulomb-like with a Stribeck peak of height ~(1+p/2) near w = W0, plus a quadratic term.
// W1 = +inf makes the last term the linear viscous D*w.
#include <cmath>

namespace stickslip::plant {

struct FrictionLaw {
  double mu = 0;         // friction coefficient [-]
  double normal = 0;     // normal force (weight on bit, or wall contact force) [N]
  double radius = 0;     // contact radius [m]
  double omega0 = 1;     // Stribeck transition speed [rad/s]
  double p = 0;          // start (static) friction parameter [-]
  double D = 0;          // damping coefficient [N m s/rad]
  double omega1 = INFINITY;  // transition speed of the well [rad/s]

  double scale() const { return mu * normal * radius; }

  double torque(double w) const {
    const double w0 = omega0, s2 = w * w + w0 * w0;
    const double quad = std::isinf(omega1) ? -1.0 : (w / omega1 - 1.0);
    return scale() * (w / std::sqrt(s2) + p * w0 * w / s2) - D * w * quad;
  }

  // dT/dw, analytic (used by the Jacobian, linearization and the reduced model).
  double slope(double w) const {
    const double w0 = omega0, s2 = w * w + w0 * w0;
    const double dquad = std::isinf(omega1) ? -1.0 : (2.0 * w / omega1 - 1.0);
    return scale() * (w0 * w0 / (s2 * std::sqrt(s2)) + p * w0 * (w0 * w0 - w * w) / (s2 * s2)) -
           D * dquad;
  }

  // d2T/dw2, analytic (the NMPC's linearly implicit prediction is exact in its gradient only
  // with the slope's own derivative).
  double curvature(double w) const {
    const double w0 = omega0, w0sq = w0 * w0, s2 = w * w + w0sq;
    const double dd = std::isinf(omega1) ? 0.0 : 2.0 / omega1;
    return scale() * (-3.0 * w0sq * w / (s2 * s2 * std::sqrt(s2)) -
                      2.0 * p * w0 * w * (3.0 * w0sq - w * w) / (s2 * s2 * s2)) -
           D * dd;
  }

  // torque(w) and slope(w) together (the NMPC's inner loop, where this is the critical path of
  // every RK4 stage): 1/sqrt(s2) as sqrt(s2) * (1/s2), the root and the division in parallel.
  void torque_and_slope(double w, double& t, double& s) const {
    const double w0 = omega0, w0sq = w0 * w0, w2 = w * w, s2 = w2 + w0sq;
    // (s2 past ~1e308 is inf, and inf * 0 would be NaN where w / sqrt(s2) is 0: a diverged
    // prediction must still give a finite torque, as torque() does.)
    const double inv = 1.0 / s2, irs = s2 < 1e300 ? std::sqrt(s2) * inv : 1.0 / std::sqrt(s2);
    const bool lin = std::isinf(omega1);
    const double quad = lin ? -1.0 : (w / omega1 - 1.0);
    const double dquad = lin ? -1.0 : (2.0 * w / omega1 - 1.0);
    const double k = scale(), pw0 = p * w0;
    t = k * w * (irs + pw0 * inv) - D * w * quad;
    s = k * inv * (w0sq * irs + pw0 * (w0sq - w2) * inv) - D * dquad;
  }
};

}  // namespace stickslip::plant
