# Daemon tests: real-time runtime, stickslipd/plant_sim apps, systemd units, HIL and soak on vcan.
add_library(stickslip_tick_probe STATIC tick_probe.cpp)
target_include_directories(stickslip_tick_probe PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(test_runtime test_runtime.cpp)
# The probe replaces operator new: link it as an object so the replacement is always taken.
target_link_libraries(test_runtime PRIVATE stickslip_runtime stickslip_test_main
  $<TARGET_OBJECTS:stickslip_tick_probe>)
add_dependencies(test_runtime stickslip_tick_probe)
target_include_directories(test_runtime PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME daemon_runtime COMMAND test_runtime)
set_tests_properties(daemon_runtime PROPERTIES TIMEOUT 60 LABELS daemon)

# systemd units: verify (ExecStart pointed at this build's binaries), security exposure <= 2.0,
# and the networkd files.
set(UNIT_CHECK ${CMAKE_CURRENT_SOURCE_DIR}/check_units.sh)
set(UNIT_DIR ${PROJECT_SOURCE_DIR}/systemd)
add_test(NAME systemd_verify COMMAND bash ${UNIT_CHECK} ${UNIT_DIR} ${PROJECT_BINARY_DIR}/bin verify)
add_test(NAME systemd_security COMMAND bash ${UNIT_CHECK} ${UNIT_DIR} "" security)
add_test(NAME systemd_network COMMAND bash ${UNIT_CHECK} ${UNIT_DIR} "" network)
set_tests_properties(systemd_verify systemd_security systemd_network PROPERTIES TIMEOUT 60 LABELS daemon)

if(TARGET stickslipd_core)
  add_executable(test_stickslipd_core test_stickslipd_core.cpp)
  target_link_libraries(test_stickslipd_core PRIVATE stickslipd_core stickslip_test_main
    $<TARGET_OBJECTS:stickslip_tick_probe>)
  add_dependencies(test_stickslipd_core stickslip_tick_probe)
  target_include_directories(test_stickslipd_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME daemon_core COMMAND test_stickslipd_core)
  set_tests_properties(daemon_core PROPERTIES TIMEOUT 120 LABELS daemon)
endif()
