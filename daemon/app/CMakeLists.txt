# stickslipd: the controller daemon.

# The supervisor of the tick: mode state machine, speed guard, fallback policy and setpoint guard, the solver's
# deadline worker, the phase lock to the plant's frames.
add_library(stickslipd_supervisor STATIC src/supervisor/state_machine.cpp)
target_include_directories(stickslipd_supervisor PUBLIC include)
target_link_libraries(stickslipd_supervisor PUBLIC stickslip_rt)

# The tick (core), config, controller set and telemetry are a library so tests drive the tick
# with frames in memory.
add_library(stickslipd_core STATIC src/config.cpp src/well_inputs.cpp src/bus_io.cpp src/supervision.cpp src/controller_manager.cpp src/core.cpp
  src/controllers.cpp
  src/telemetry.cpp src/model_bank.cpp)
target_include_directories(stickslipd_core PUBLIC include)
target_link_libraries(stickslipd_core PUBLIC stickslipd_supervisor stickslip_control stickslip_model
  stickslip_proto stickslip_rt stickslip_common)
# closed_loop.json of the artifact (the well's best tuned baseline): read with Debian's JSON library.
target_link_libraries(stickslipd_core PRIVATE nlohmann_json::nlohmann_json)

# Solver faults injected for tests (--inject-solver): a wrapper around the production solver,
# linked only by stickslipd and the tests.
add_library(stickslipd_fault_injection STATIC src/fault_injection.cpp)
target_link_libraries(stickslipd_fault_injection PUBLIC stickslipd_core)

add_executable(stickslipd src/main.cpp)
target_link_libraries(stickslipd PRIVATE stickslipd_core stickslipd_fault_injection
  stickslip_heap_hook CLI11::CLI11)
set_target_properties(stickslipd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS stickslipd RUNTIME DESTINATION bin)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/stickslipd.service ${PROJECT_SOURCE_DIR}/systemd/plant_sim.service
  DESTINATION lib/systemd/system)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/80-vcan0.netdev ${PROJECT_SOURCE_DIR}/systemd/80-vcan0.network
  DESTINATION lib/systemd/network)
