# stickslipd: the controller daemon. The tick (core), config and controller set are a library
# so tests drive the tick with frames in memory.
add_library(stickslipd_core STATIC src/config.cpp src/core.cpp src/controllers.cpp src/telemetry.cpp)
target_include_directories(stickslipd_core PUBLIC include)
target_link_libraries(stickslipd_core PUBLIC stickslip_runtime stickslip_control stickslip_model
  stickslip_proto stickslip_common)

add_executable(stickslipd src/main.cpp)
target_link_libraries(stickslipd PRIVATE stickslipd_core stickslip_heap_hook CLI11::CLI11)
set_target_properties(stickslipd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS stickslipd RUNTIME DESTINATION bin)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/stickslipd.service ${PROJECT_SOURCE_DIR}/systemd/plant_sim.service
  DESTINATION lib/systemd/system)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/80-vcan0.netdev ${PROJECT_SOURCE_DIR}/systemd/80-vcan0.network
  DESTINATION lib/systemd/network)
