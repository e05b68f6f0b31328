# Controller tests: allocation-free steps, exact NMPC gradients and constraint handling, and the
# issue-4 scenarios on the full-order plant with their KPIs asserted at the level reached.
add_executable(test_control_unit test_unit.cpp test_allocation.cpp test_shooting.cpp)
target_link_libraries(test_control_unit PRIVATE stickslip_control stickslip_test_main
                      stickslip_alloc_guard)
add_test(NAME control_unit COMMAND test_control_unit)
set_tests_properties(control_unit PROPERTIES TIMEOUT 60 LABELS control)

add_executable(test_control_scenarios test_scenarios.cpp)
target_link_libraries(test_control_scenarios PRIVATE stickslip_eval stickslip_reduction
                      stickslip_test_main)
target_compile_definitions(test_control_scenarios PRIVATE
  CONTROL_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_test(NAME control_scenarios COMMAND test_control_scenarios)
set_tests_properties(control_scenarios PROPERTIES TIMEOUT 1200 LABELS control)
