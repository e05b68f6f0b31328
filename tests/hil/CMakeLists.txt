# The HIL harness's own logic without processes: the soak's cycle (schedule, scenario, episodes)
# and the fault suite's run-wide guarantee check; which status frame each tick of a real-time
# run used (loop_delay).
if(TARGET stickslip_hil)
  add_executable(test_soak_cycle test_soak_cycle.cpp)
  target_link_libraries(test_soak_cycle PRIVATE stickslip_hil stickslip_test_main)
  target_include_directories(test_soak_cycle PRIVATE ${PROJECT_SOURCE_DIR}/tools/hil/src)
  add_test(NAME hil_soak_cycle COMMAND test_soak_cycle)
  set_tests_properties(hil_soak_cycle PROPERTIES TIMEOUT 60 LABELS hil)
  add_executable(test_loop_delay test_loop_delay.cpp)
  target_link_libraries(test_loop_delay PRIVATE stickslip_hil stickslip_test_main)
  add_test(NAME hil_loop_delay COMMAND test_loop_delay)
  set_tests_properties(hil_loop_delay PROPERTIES TIMEOUT 60 LABELS hil)
endif()
