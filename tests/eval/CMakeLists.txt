# The scenarios of issue 4 in process (tools/eval's closed loop on the full-order plant), with
# their KPIs asserted; the committed models are in tests/control/data.
add_executable(test_eval_scenarios test_scenarios.cpp test_options.cpp test_well_targets.cpp
               test_model_error.cpp test_replay.cpp)
target_link_libraries(test_eval_scenarios PRIVATE stickslip_eval stickslip_reduction
                      stickslip_test_main)
target_compile_definitions(test_eval_scenarios PRIVATE
  CONTROL_DATA="${CMAKE_CURRENT_SOURCE_DIR}/../control/data")
add_test(NAME eval_scenarios COMMAND test_eval_scenarios)
set_tests_properties(eval_scenarios PROPERTIES TIMEOUT 1200 LABELS eval)
