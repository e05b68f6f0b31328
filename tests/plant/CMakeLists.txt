# Plant model: thesis Example 3.1, code-to-code against RK4, physics checks, preset facts,
# config validation, allocation-free stepping.
add_executable(plant_tests
  test_example31.cpp test_code_to_code.cpp test_physics.cpp test_presets.cpp
  test_config_errors.cpp test_alloc.cpp test_jacobian.cpp test_delay_line.cpp test_torque_drag.cpp test_rig_depth.cpp test_well_figures.cpp test_model_error.cpp
  helpers.cpp)
target_link_libraries(plant_tests PRIVATE stickslip_plant stickslip_rig stickslip_test_main stickslip_alloc_guard)
catch_discover_tests(plant_tests TEST_PREFIX "plant: ")
