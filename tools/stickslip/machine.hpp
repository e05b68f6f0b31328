#pragma once
// What a benchmark ran on. Timings here differ by 2-3x between the CPUs this project's
// machines have had (docs/controllers.md, "Solve time"), so every bench report names its CPU.
#include <string>

#include "stickslip/hil/vcan.hpp"

namespace stickslip::cli {

struct Machine {
  std::string cpu;   // /proc/cpuinfo "model name", with family and model ("?" if unknown)
  long cpus = 0;     // online logical CPUs
  double mhz = 0;    // CPU 0's clock as /proc/cpuinfo reports it at the time (0 if unknown)
};

Machine describe_machine();
std::string to_string(const Machine& m);  // "AMD EPYC (family 26, model 2), 2 CPUs, 2096 MHz"

// The host's CPU, also from inside tools/vcan-run, whose user-mode kernel has a CPU of its own
// in /proc/cpuinfo: hil::reexec_in_vcan passes the host's description in kHostMachineEnv.
using hil::kHostMachineEnv;
std::string describe_host();

}  // namespace stickslip::cli
