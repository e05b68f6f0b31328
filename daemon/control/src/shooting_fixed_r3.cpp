// The fixed-size shooting kernels of order 3 (shooting_kernel.hpp).
#include "shooting_kernel.hpp"

#if STICKSLIP_SHOOTING_FIXED_KERNELS
namespace stickslip::control::shooting_detail {
template std::unique_ptr<ShootingCost> by_channels<3>(const model::ReducedModel&, const ShootingProblem&);
}  // namespace stickslip::control::shooting_detail
#endif
