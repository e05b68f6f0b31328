// Which status frame each of stickslipd's ticks used (tools/hil/src/loop_delay.cpp): what the
// real-time comparison's replay and the loop-delay figures stand on.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "stickslip/hil/logs.hpp"
#include "stickslip/hil/loop_delay.hpp"

using namespace stickslip::hil;

namespace {

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("test_loop_delay_" + std::to_string(getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p;
}

// Plant steps 2.22-2.28 s of a real run (unix time 1000 + t; published 0.15 ms late): the drive's
// speed held over two steps, the torque at 2.25 and 2.26 s within 0.2 N m of each other.
const char* kTruth =
    "t,setpoint,top_drive_speed,surface_torque,lateness_us,unix_time\n"
    "2.22,8.812,8.812,2584.7689,150,1002.22\n"
    "2.23,8.862,8.862,2609.0062,150,1002.23\n"
    "2.24,8.862,8.862,2599.2164,150,1002.24\n"
    "2.25,8.856,8.856,2593.8238,150,1002.25\n"
    "2.26,8.856,8.856,2593.9694,150,1002.26\n"
    "2.27,8.786,8.786,2554.9799,150,1002.27\n"
    "2.28,8.786,8.786,2566.6148,150,1002.28\n";

}  // namespace

TEST_CASE("loop delay: a tick goes to the frame nearest its phase among those that decode alike",
          "[hil][loop-delay]") {
  // The ticks due 3 ms after the 2.23, 2.25 and 2.27 s frames, reading what they decode to
  // (2594 N m: both 2.25 and 2.26 s round to it; 2.26 is the nearer in value, 2.25 in time).
  const fs::path truth = write("truth.csv", kTruth);
  const fs::path tele = write("telemetry.csv",
      "unix_time,lateness_us,status_age_us,top_drive_speed,motor_torque,setpoint,sent,mode\n"
      "1002.2330,150,2900,8.862,2609,8.862,1,ACTIVE\n"
      "1002.2530,150,2900,8.856,2594,8.856,1,ACTIVE\n"
      "1002.2730,150,2900,8.786,2555,8.786,1,ACTIVE\n");
  const LoopDelay d = measure_loop_delay(read_csv(truth), read_csv(tele), "surface_torque");
  REQUIRE(d.status_t.size() == 3);
  CHECK(d.status_t[0] == Approx(2.23));
  CHECK(d.status_t[1] == Approx(2.25));
  CHECK(d.status_t[2] == Approx(2.27));
  CHECK(d.unfound == 0);
  fs::remove(truth);
  fs::remove(tele);
}

TEST_CASE("loop delay: a late tick goes to the frame it read after its due time", "[hil][loop-delay]") {
  // Due 3 ms after the 2.23 s frame, woken 45 ms late: it read the 2.27 s frame, 0.8 ms old.
  const fs::path truth = write("truth3.csv", kTruth);
  const fs::path tele = write("telemetry3.csv",
      "unix_time,lateness_us,status_age_us,top_drive_speed,motor_torque,setpoint,sent,mode\n"
      "1002.2330,45000,800,8.786,2555,8.786,1,STANDBY\n");
  const LoopDelay d = measure_loop_delay(read_csv(truth), read_csv(tele), "surface_torque");
  REQUIRE(d.status_t.size() == 1);
  CHECK(d.status_t[0] == Approx(2.27));
  fs::remove(truth);
  fs::remove(tele);
}

TEST_CASE("loop delay: a tick whose values no frame decodes to is not placed", "[hil][loop-delay]") {
  const fs::path truth = write("truth2.csv", kTruth);
  const fs::path tele = write("telemetry2.csv",
      "unix_time,lateness_us,status_age_us,top_drive_speed,motor_torque,setpoint,sent,mode\n"
      "1002.2530,150,2900,8.856,2597,8.856,1,ACTIVE\n");  // 3 N m off every frame
  const LoopDelay d = measure_loop_delay(read_csv(truth), read_csv(tele), "surface_torque");
  REQUIRE(d.status_t.size() == 1);
  CHECK(std::isnan(d.status_t[0]));
  CHECK(d.unfound == 1);
  fs::remove(truth);
  fs::remove(tele);
}
