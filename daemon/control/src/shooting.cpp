// Single-shooting cost with its exact gradient by the adjoint (shooting.hpp): the checks every
// kernel needs, then the integrator's kernel (shooting_rk4.cpp, shooting_rosenbrock.cpp; what
// they share is shooting_kernel.hpp).
#include "stickslip/control/shooting.hpp"

#include "shooting_kernel.hpp"
#include "stickslip/common/error.hpp"

namespace stickslip::control {

std::unique_ptr<ShootingCost> make_shooting_cost(const model::ReducedModel& m,
                                                 const ShootingProblem& pb, KernelChoice choice) {
  const std::size_t moves = pb.blocks.size();
  if (moves < 1) throw InputError("nmpc.blocks", "needs at least one move");
  if (pb.steps.size() != pb.h.size() || pb.steps.size() < moves || pb.steps.size() > moves + 1)
    throw InputError("nmpc", "shooting problem: one RK4 step count and size per segment");
  if (m.order() < 1) throw InputError("nmpc", "the reduced model has no state");
  if (pb.integrator == Integrator::kRosenbrock)
    return shooting_detail::make_rosenbrock_cost(m, pb, choice);
  return shooting_detail::make_rk4_cost(m, pb, choice);
}

}  // namespace stickslip::control
