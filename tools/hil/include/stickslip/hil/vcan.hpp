#pragma once
// The harness commands run on vcan0 inside tools/vcan-run (a private network namespace, or the
// user-mode-linux kernel where the host has no CAN): called outside, they re-run themselves
// there with STICKSLIP_IN_VCAN=1.
#include <string>

namespace stickslip::hil {

// The host's CPU description goes into the VM in this variable: inside user-mode linux
// /proc/cpuinfo describes the VM's own CPU.
inline constexpr const char* kHostMachineEnv = "STICKSLIP_HOST_MACHINE";

bool inside_vcan();
// Runs this command again inside tools/vcan-run; returns its status, or exits 77 (skipped)
// when vcan-run says this build cannot run on the vcan available.
int reexec_in_vcan(double timeout_s, const std::string& host_description);

}  // namespace stickslip::hil
