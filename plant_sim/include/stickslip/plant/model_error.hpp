#pragma once
// A plant unlike the well its controller was commissioned for (issue 32's model-error set):
// the string longer or stiffer, friction, the bit law and the weight on bit changed, the torque
// sensor off, the drive slower. One description for `stickslip eval --set model-error` and for
// `plant_sim --model-error` (so `stickslip hil --model-error`): the same plant either way.
#include <string>

#include "stickslip/plant/model.hpp"

namespace stickslip::plant {

// Every factor 1 and offset 0 (and bit_p < 0) is the well as written.
struct ModelError {
  double length = 1;         // string length: every element's (k / s, inertia, viscous and wall
                             // contact x s; the BHA with the pipe: a simplification)
  double stiffness = 1;      // pipe stiffness (every k)
  double wall_friction = 1;  // wall contact forces
  double bit_friction = 1;   // the bit's friction coefficient mu
  double bit_p = -1;         // the bit law's static-friction parameter p (< 0: the well's)
  double wob = 1;            // weight on bit
  double sensor_bias = 0;    // torque sensor offset, a fraction of the steady torque
  double sensor_scale = 1;   // torque sensor gain
  double drive_gain = 1;     // the PI drive's kp and ki
  double drive_inertia = 1;  // the top drive's inertia

  bool none() const;
};

// `base` changed as `e` says (the sensor terms are the rig's: sensor_torque()).
Model apply_model_error(const Model& base, const ModelError& e);

// The torque a sensor with e's bias and gain reports for `torque`; `steady` is the steady
// torque the bias is a fraction of (at the run's target, on the changed plant).
inline double sensor_torque(const ModelError& e, double torque, double steady) {
  return e.sensor_scale * torque + e.sensor_bias * steady;
}

// "length=1.3,wall_mu=0.7": keys length, stiffness, wall_mu, bit_mu, bit_p, wob (factors),
// sensor_bias (a fraction of the steady torque: 0.05 is +5 %), sensor_gain, drive_gain,
// drive_inertia. Each key once; a value out of its range (factors 0.2-5, bit_p 0.1-10,
// sensor_bias -0.5-0.5, sensor_gain 0.5-2) or an unknown key throws InputError naming it, under
// `where` (the option).
ModelError parse_model_error(const std::string& text, const std::string& where);
// The text parse_model_error() reads back (12 digits), the keys that differ from the well only
// ("" for none). Spaces are ignored; an empty item is refused.
std::string format_model_error(const ModelError& e);

}  // namespace stickslip::plant
