#pragma once
// Readers for what a run leaves behind: the processes' CSVs (telemetry, truth), candump logs,
// and the lines of stickslipd's own log the harness checks (solver heap, bus counters).
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace stickslip::hil {
namespace fs = std::filesystem;

// A CSV with a header row, as columns of doubles (non-numbers -> NaN; text columns kept).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> cols;
  std::vector<std::vector<std::string>> text;  // per column; empty for a column not kept as text
  const std::vector<double>& col(const std::string& name) const;
  const std::vector<std::string>& txt(const std::string& name) const;
  std::size_t rows() const;
};
Csv read_csv(const fs::path& p);
// Keeps the text of only these columns (an hour's telemetry as text of every cell would not
// fit the 512 MB of user-mode linux); txt() of another column throws naming it.
Csv read_csv(const fs::path& p, const std::vector<std::string>& text_columns);
// The p-th percentile (0..100) of the finite values, linearly interpolated; 0 if none.
double percentile(std::vector<double> v, double p);

// Frames per id in a candump -L log, and alive-counter gaps (lost frames) per id.
struct BusLogSummary {
  std::map<unsigned, uint64_t> frames, gaps;
  uint64_t total_frames() const;
  uint64_t total_gaps() const;
};
BusLogSummary summarize_bus_log(const fs::path& p);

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
// The controllers that solve on the solver heap.
inline bool is_mpc(const std::string& controller) {
  return controller == "nmpc" || controller == "linear-mpc";
}

// stickslipd's closing lines "...; bus rx_frames=... crc_errors=..." and "stickslipd: socket
// io_errors=..." (keys prefixed "socket."), summed over the given logs.
std::map<std::string, uint64_t> daemon_counters(const std::vector<fs::path>& logs);

}  // namespace stickslip::hil
