#pragma once
// The oracle of one scenario: an open-loop optimal control of the full-order plant from the
// state at the scenario's reference time t_ref (the switch-on, the step, the load step), with
// the full state known, within the speed bounds, the slew and a cap on the surface torque.
//
// The decision is the top-drive setpoint after t_ref: piecewise linear on knots `knot_spacing`
// apart over `horizon` seconds, then held. Its variables are the slopes of the pieces, boxed by
// the slew limit (so every profile keeps the slew exactly and the search needs no clipping);
// before t_ref the setpoint in force (r0) is held. Each profile is played through eval's closed
// loop (playback.hpp): the same plant, ticks, limit checks and settle KPI as every controller.
//
// Settle time is a step function of the profile, so the search works on goals: for a goal G the
// bit speed must stay in the KPI's band (+-5 % of the target) at every tick from t_ref + G to the
// end of a window (the horizon + 5.5 s), and the peak surface torque after t_ref within the cap.
// "slsqp" (the default) takes these as one constraint per tick with the time-weighted squared
// bit-speed error (ITSE) as objective, their gradients by forward differences of whole runs (one
// run per knot: every constraint's gradient from the same runs); the derivative-free methods
// minimise the squared band excursion after G plus the squared torque excess. The goals step
// below the best settle time found (a step of 10 % of it, grown by half after a goal met, halved
// after one missed, down to one tick), each one local search from the best profile so far.
// Then a polish: BOBYQA on a piecewise-linear correction (same knots, 0 at the horizon's end) to
// the best schedule, whose correction 0 is that schedule itself, for one tick better per round.
//
// The warm start is a controller's run of the same scenario: its applied setpoints replayed
// exactly are the first candidate, their fit by slopes the first profile searched. Every
// candidate's settle time is eval's KPI on the full run; the oracle keeps the shortest among
// runs that settle, break no limit and keep the cap. So it is never slower than its warm start.
#include <functional>
#include <string>
#include <vector>

#include "stickslip/eval/closed_loop.hpp"

namespace stickslip::floor {

struct OracleOptions {
  double knot_spacing = 0.1;  // [s]; widened so that there are at most max_knots
  int max_knots = 40;
  double horizon = 0;         // [s] after t_ref; 0: the warm start's settle + 1.5 s within [1.5, 6] s
  int goals = 6;              // local searches (bisection steps of the goal)
  int runs_per_goal = 200;    // plant runs per local search
  std::string algorithm = "slsqp";  // slsqp; derivative-free: bobyqa, cobyla, sbplx
  double fd_step = 0.05;      // forward-difference step of a slope [rad/s^2] (slsqp)
  int polish_runs = 150;      // plant runs of each polish round (0: none)
  double torque_cap = INFINITY;  // peak surface torque after t_ref [N m]
};

// One local search: its goal, the best settle time after it, its plant runs.
struct GoalRound {
  double goal = 0, best_settle = -1;
  int runs = 0;
};

struct OracleResult {
  eval::RunResult run;            // the best candidate's run (KPIs and trace; setpoint = profile)
  eval::Kpis warm;                // the warm start replayed
  eval::Kpis warm_fit;            // the warm start's fit by slopes (the search's first profile)
  bool from_search = false;       // the best is a searched profile (not the replay)
  std::vector<double> schedule;   // the best candidate's setpoint per tick
  std::vector<double> knot_times; // [s] absolute
  std::vector<GoalRound> rounds;
  int runs = 0;                   // plant runs in all (full and windowed)
  double seconds = 0;             // wall time
  double cpu_seconds = 0;         // the thread's CPU time (independent of the machine's load)
};

// Progress: one call per plant run (the round, runs so far, best settle so far; -1: never).
using OracleProgress = std::function<void(const GoalRound& round, int runs, double best)>;

// Settle time as an ordering: never settles = +inf.
double settle_or_inf(const eval::Kpis& k);

// Whether a run counts for the floor: no plant failure, no limit broken, torque within cap.
bool admissible(const eval::Kpis& k, double torque_cap);

// Throws InputError("--algorithm", ...) for an unknown name.
void check_algorithm(const std::string& name);

// `warm` is a controller's run of `spec` (its trace's setpoints are the warm start), `period`
// its control period.
OracleResult solve_oracle(const plant::Model& model, const plant::SimOptions& sim,
                          const eval::ScenarioSpec& spec, double omega_max,
                          const eval::RunResult& warm, double period, const OracleOptions& o,
                          const OracleProgress& progress = {});

}  // namespace stickslip::floor
