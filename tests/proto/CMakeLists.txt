# Protocol tests. Pure codec/CRC/E2E/log tests run anywhere; bus tests run on a real vcan0
# through tools/vcan-run (private netns on the host, else a user-mode-linux kernel).
add_executable(proto_unit_tests test_crc8.cpp test_codec.cpp test_receiver.cpp
  test_candump_log.cpp test_socket_units.cpp test_bus_log_check.cpp)
target_link_libraries(proto_unit_tests PRIVATE stickslip_proto stickslip_test_main)
add_test(NAME proto_unit COMMAND proto_unit_tests)

# Bus tests on a real vcan0 through the harness (one user-mode-linux boot for all of them
# when the host kernel has no CAN). Run from the build dir so their scratch files stay there.
add_executable(proto_vcan_tests test_vcan_bus.cpp)
target_link_libraries(proto_vcan_tests PRIVATE stickslip_proto stickslip_test_main)
add_test(NAME proto_vcan
  COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-run --timeout 120 $<TARGET_FILE:proto_vcan_tests>
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(proto_vcan PROPERTIES TIMEOUT 150 SKIP_RETURN_CODE 77
  ENVIRONMENT "${STICKSLIP_VCAN_TEST_ENV}")

# The harness itself: vcan0 up, cwd/env carried over, exit status, missing UML, timeout.
add_test(NAME proto_vcan_run_selftest
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vcan_run_selftest.sh ${PROJECT_SOURCE_DIR}/tools/vcan-run)
set_tests_properties(proto_vcan_run_selftest PROPERTIES TIMEOUT 120)
