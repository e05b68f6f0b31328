#pragma once
// Cross-check of a process's own bus log (`--bus-log` of stickslipd / plant_sim) against the
// bus as candump recorded it: `stickslip hil` runs it after every run.
#include <cstdint>
#include <filesystem>
#include <string>

namespace stickslip::proto {

struct BusLogCheck {
  uint64_t frames = 0;          // records in the process log
  uint64_t decode_failures = 0; // frames the codec refused (must be 0: all are the project's)
  uint64_t ids = 0;             // distinct ids
  std::string error;            // "" when every id's sequence is a contiguous run of candump's
};

// Reads both logs with the project's candump reader and decodes every frame of `process_log`
// through the generated codec. For each id, the process's payload sequence must appear, in
// order and without gaps, in candump's sequence of that id (aligned at the first frame by
// payload and nearest timestamp, within 50 ms): the process logged exactly what it sent and
// received. Throws InputError naming a file that cannot be read or parsed.
BusLogCheck check_bus_log(const std::filesystem::path& process_log,
                          const std::filesystem::path& candump_log);

}  // namespace stickslip::proto
