#pragma once
// The lockstep handshake (plant_sim --lockstep with stickslipd --lockstep), in one place for both
// sides. Each control period:
//   plant_sim sends the period's status frames, then a PlantHeartbeat: the period is closed;
//   stickslipd ticks on it (the frames up to it are the tick's input) and ends its tick with
//   its ControllerStatus (after the setpoint);
//   plant_sim takes that ControllerStatus as the end of the tick and steps the next period.
// Until stickslipd's first tick plant_sim offers the start state again every 0.5 s.
#include <linux/can.h>

#include "stickslip/proto/rig_messages.hpp"

namespace stickslip::proto::lockstep {

// A standard (11-bit) data frame with this id: not extended, not an error frame.
inline constexpr bool is_frame(const can_frame& f, canid_t id) noexcept {
  return (f.can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG | CAN_SFF_MASK)) == id;
}
// stickslipd's side: the frame that closes plant_sim's period (tick now).
inline constexpr bool closes_period(const can_frame& f) noexcept { return is_frame(f, PlantHeartbeat::kId); }
// plant_sim's side: the frame that ends stickslipd's tick (step the next period).
inline constexpr bool ends_tick(const can_frame& f) noexcept { return is_frame(f, ControllerStatus::kId); }

}  // namespace stickslip::proto::lockstep
