#pragma once
// Offline closed-loop scenarios on the full-order plant (CVODE, 10 ms) with a controller at its
// own period, and their figures of merit. Used by `stickslip eval`, hil, bench and the tests;
// not real-time.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "stickslip/control/controller.hpp"
#include "stickslip/eval/kpis.hpp"
#include "stickslip/eval/scenario.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/model.hpp"

namespace stickslip::eval {

struct RunResult {
  std::string scenario, controller;
  double slew = 0;
  Kpis kpi;
  Trace trace;  // one sample per control period
  std::vector<double> step_seconds;      // wall time of each step()
  std::vector<double> step_cpu_seconds;  // thread CPU time of each step() (load-independent)
};

using ControllerFactory = std::function<std::unique_ptr<control::Controller>(const control::Limits&)>;

RunResult run_scenario(const plant::Model& model, const plant::SimOptions& sim,
                       const ScenarioSpec& spec, const ControllerFactory& make,
                       double omega_max);

}  // namespace stickslip::eval
