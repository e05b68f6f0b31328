#pragma once
// Child processes of the harness: start one with its output in a file, wait for it with a
// timeout, stop it (SIGTERM, then SIGKILL), and find the programs of this build.
#include <sys/types.h>

#include <string>
#include <vector>

namespace stickslip::hil {

// stickslipd / plant_sim: in bin_dir if given, else the build's bin/ next to tools/, else PATH.
std::string find_program(const std::string& name, const std::string& bin_dir);
// fork + execvp with stdout and stderr to out_path.
pid_t spawn(const std::vector<std::string>& argv, const std::string& out_path);
// Exit status (128 + signal when killed), -1 if still running after timeout_s, -2 on error.
int wait_for(pid_t pid, double timeout_s);
// SIGTERM, then SIGKILL after grace_s; the exit status.
int terminate(pid_t pid, double grace_s);
// SIGKILL and reap.
void kill_now(pid_t pid);
void sleep_s(double s);

}  // namespace stickslip::hil
