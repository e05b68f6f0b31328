# The full-order drill-string plant: model, config loading, CVODE simulator, linearization.
add_library(stickslip_plant STATIC
  src/config.cpp
  src/dynamics.cpp
  src/linearize.cpp
  src/simulator.cpp
  src/rk4.cpp
  src/metrics.cpp)
target_include_directories(stickslip_plant PUBLIC include)
target_link_libraries(stickslip_plant PUBLIC stickslip_common Eigen3::Eigen SUNDIALS::cvode)
add_subdirectory(app)
