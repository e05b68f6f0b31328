# The full-order drill-string plant. Two libraries, so that the controller side can use the
# model without the integrator:
#  - stickslip_plant_model: the model (eq. 3.27), friction, config loading, linearization, an
#    RK4 stepper and metrics (what the reduced models and the controllers build on);
#  - stickslip_plant: the model plus the CVODE simulator (plant_sim, commissioning, eval).
add_library(stickslip_plant_model STATIC
  src/config.cpp
  src/survey.cpp
  src/torque_drag.cpp
  src/dynamics.cpp
  src/linearize.cpp
  src/rk4.cpp
  src/metrics.cpp
  src/depth.cpp
  src/well_figures.cpp
  src/model_error.cpp)
target_include_directories(stickslip_plant_model PUBLIC include)
target_link_libraries(stickslip_plant_model PUBLIC stickslip_common Eigen3::Eigen)

add_library(stickslip_plant STATIC src/simulator.cpp)
target_link_libraries(stickslip_plant PUBLIC stickslip_plant_model SUNDIALS::cvode)
add_subdirectory(app)
