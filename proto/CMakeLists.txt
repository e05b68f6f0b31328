# Rig bus: codec generated from rig.dbc at build time, E2E checks, SocketCAN transport, bus logs.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(PROTO_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(PROTO_GEN_HEADER ${PROTO_GEN_DIR}/stickslip/proto/rig_messages.hpp)
add_custom_command(
  OUTPUT ${PROTO_GEN_HEADER}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PROTO_GEN_DIR}/stickslip/proto
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/gen_codec.py
          ${CMAKE_CURRENT_SOURCE_DIR}/rig.dbc --header ${PROTO_GEN_HEADER}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen_codec.py ${CMAKE_CURRENT_SOURCE_DIR}/rig.dbc
  COMMENT "Generating rig_messages.hpp from rig.dbc"
  VERBATIM)
add_custom_target(stickslip_proto_codegen DEPENDS ${PROTO_GEN_HEADER})

add_library(stickslip_proto STATIC
  ${PROTO_GEN_HEADER}
  src/codec_support.cpp
  src/controller_names.cpp
  src/e2e.cpp
  src/receiver.cpp
  src/can_socket.cpp
  src/candump_writer.cpp
  src/candump_reader.cpp
  src/log_flusher.cpp
  src/bus_log.cpp
  src/bus_log_check.cpp)
add_dependencies(stickslip_proto stickslip_proto_codegen)
target_include_directories(stickslip_proto PUBLIC include ${PROTO_GEN_DIR})
target_link_libraries(stickslip_proto PUBLIC stickslip_common stickslip_rt)

# docs/protocol.md carries the frame table generated from the DBC; fail when it is stale.
add_test(NAME proto_doc_table
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/gen_codec.py
          ${CMAKE_CURRENT_SOURCE_DIR}/rig.dbc --check-doc ${PROJECT_SOURCE_DIR}/docs/protocol.md)

find_package(Threads REQUIRED)
target_link_libraries(stickslip_proto PUBLIC Threads::Threads)

# Replays a candump log through the codec: one decoded line per frame, then the bus counters.
add_executable(stickslip-bus-replay apps/bus_replay.cpp)
target_link_libraries(stickslip-bus-replay PRIVATE stickslip_proto)
