# Protocol tests. Pure codec/CRC/E2E/log tests run anywhere; bus tests run on a real vcan0
# through tools/vcan-run (private netns on the host, else a user-mode-linux kernel).
add_executable(proto_unit_tests test_crc8.cpp test_codec.cpp test_receiver.cpp
  test_candump_log.cpp test_socket_units.cpp)
target_link_libraries(proto_unit_tests PRIVATE stickslip_proto stickslip_test_main)
add_test(NAME proto_unit COMMAND proto_unit_tests)
