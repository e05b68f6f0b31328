// The hot cost of one evaluation (nmpc_bench.hpp).
#include "stickslip/control/nmpc_bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

namespace stickslip::control {

double hot_evaluation_seconds(Nmpc& nm, const HotEvaluation& h) {
  Measurement m;
  m.top_drive_speed = h.speed;
  nm.reset(m, h.speed, h.speed);
  std::vector<double> p0(static_cast<std::size_t>(nm.moves()), h.speed), p1(p0), g(p0);
  for (double& v : p1) v += 0.5;
  double best = INFINITY, sink = 0;
  for (int b = 0; b < h.batches; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < h.pairs; ++i) {
      sink += nm.evaluate(p0.data(), g.data());
      sink += nm.evaluate(p1.data(), g.data());
    }
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::min(best, dt / (2.0 * h.pairs));
  }
  return std::isfinite(sink) ? best : NAN;
}

}  // namespace stickslip::control
