#pragma once
// The process harness behind `stickslip hil`, `soak` and `faults` (defined in cmd_hil.cpp):
// re-running inside tools/vcan-run, spawning and reaping the daemons, reading their CSVs.
#include <sys/types.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace stickslip::cli::harness {
namespace fs = std::filesystem;
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> cols;
  std::vector<std::vector<std::string>> text;
  const std::vector<double>& col(const std::string& name) const;
  const std::vector<std::string>& txt(const std::string& name) const;
  std::size_t rows() const;
};
// Frames per id in a candump -L log, and alive-counter gaps (lost frames) per id.
struct BusLogSummary {
  std::map<unsigned, uint64_t> frames, gaps;
};
// What stickslipd's log says about the MPCs' solver heap (rt/include/stickslip/runtime/solve_arena.hpp): its start-up
// line ("solver heap hooked" or "solver heap: system (no hook)") and its exit line ("solver
// heap: N requests served by K arenas, M fell back to the system heap").
struct SolverHeap {
  bool hooked = false, unhooked = false, reported = false;
  uint64_t served = 0, fallbacks = 0;
  int arenas = 0;
};
SolverHeap read_solver_heap(const fs::path& daemon_log);
// Empty, or why the run's solver heap fails: a request fell back to the system heap (an arena
// too small: the control path allocated); or a hooked daemon ran an MPC, unwrapped, and the
// arenas served nothing (the solve ran outside its scope). Under a wrapper such as valgrind,
// whose malloc replaces the hook, only the fallbacks are checked.
std::string solver_heap_problem(const SolverHeap& h, bool mpc, bool wrapped);
bool inside_vcan();
int reexec_in_vcan(double timeout_s);
std::string find_program(const std::string& name, const std::string& bin_dir);
pid_t spawn(const std::vector<std::string>& argv, const std::string& out_path);
int wait_for(pid_t pid, double timeout_s);
int terminate(pid_t pid, double grace_s);
Csv read_csv(const fs::path& p);
double percentile(std::vector<double> v, double p);
BusLogSummary summarize_bus_log(const fs::path& p);
}  // namespace stickslip::cli::harness
