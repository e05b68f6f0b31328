#pragma once
// Top-drive speed profiles for `stickslip sim --top-drive-speed`:
//   "7"              constant 7 rad/s from t = 0
//   "0:5,20:7,40:10" 5 rad/s from 0 s, a step to 7 at 20 s, to 10 at 40 s
// Steps are taken by the drive at its slew limit. Times must increase; speeds must be finite.
#include <string>
#include <utility>
#include <vector>

namespace stickslip::cli {

struct SpeedProfile {
  std::vector<std::pair<double, double>> points;  // (time, speed), sorted by time
  double at(double t) const;
};

SpeedProfile parse_speed_profile(const std::string& text);  // throws InputError naming the item

}  // namespace stickslip::cli
