# stickslipd tests: the tick (frames in memory), its supervisor, the injected solver faults, its config.
add_library(stickslip_tick_probe STATIC tick_probe.cpp)
target_include_directories(stickslip_tick_probe PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

if(TARGET stickslipd_supervisor)
  add_executable(test_supervisor test_supervisor.cpp)
  # The probe replaces operator new: link it as an object so the replacement is always taken.
  target_link_libraries(test_supervisor PRIVATE stickslipd_supervisor stickslip_test_main
    $<TARGET_OBJECTS:stickslip_tick_probe>)
  add_dependencies(test_supervisor stickslip_tick_probe)
  target_include_directories(test_supervisor PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME daemon_supervisor COMMAND test_supervisor)
  set_tests_properties(daemon_supervisor PROPERTIES TIMEOUT 60 LABELS daemon)
  add_executable(test_speed_guard test_speed_guard.cpp)
  target_link_libraries(test_speed_guard PRIVATE stickslipd_supervisor stickslip_test_main)
  add_test(NAME daemon_speed_guard COMMAND test_speed_guard)
  set_tests_properties(daemon_speed_guard PROPERTIES TIMEOUT 30 LABELS daemon)
endif()

if(TARGET stickslipd_core)
  add_executable(test_stickslipd_core test_stickslipd_core.cpp)
  target_link_libraries(test_stickslipd_core PRIVATE stickslipd_core stickslip_test_main
    $<TARGET_OBJECTS:stickslip_tick_probe>)
  add_dependencies(test_stickslipd_core stickslip_tick_probe)
  target_include_directories(test_stickslipd_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME daemon_core COMMAND test_stickslipd_core)
  set_tests_properties(daemon_core PROPERTIES TIMEOUT 120 LABELS daemon)

  add_executable(test_fault_injection test_fault_injection.cpp)
  target_link_libraries(test_fault_injection PRIVATE stickslipd_fault_injection stickslip_test_main)
  # The NMPC it wraps runs on the preset's model commissioned now (fixture daemon_artifact).
  target_compile_definitions(test_fault_injection PRIVATE
    DAEMON_TEST_ARTIFACT="${STICKSLIP_DAEMON_TEST_ARTIFACT}")
  add_test(NAME daemon_fault_injection COMMAND test_fault_injection)
  add_executable(test_solve_deadline test_solve_deadline.cpp)
  target_link_libraries(test_solve_deadline PRIVATE stickslipd_core stickslip_test_main)
  target_compile_definitions(test_solve_deadline PRIVATE
    DAEMON_TEST_ARTIFACT="${STICKSLIP_DAEMON_TEST_ARTIFACT}")
  add_test(NAME daemon_solve_deadline COMMAND test_solve_deadline)
  set_tests_properties(daemon_solve_deadline PROPERTIES TIMEOUT 60 LABELS daemon
    FIXTURES_REQUIRED daemon_artifact)
  set_tests_properties(daemon_fault_injection PROPERTIES TIMEOUT 60 LABELS daemon
    FIXTURES_REQUIRED daemon_artifact)

  add_executable(test_daemon_config test_daemon_config.cpp)
  target_link_libraries(test_daemon_config PRIVATE stickslipd_core stickslip_test_main)
  # The stale-artifact case uses the thesis well's artifact (fixture daemon_artifact) for another well.
  target_compile_definitions(test_daemon_config PRIVATE STICKSLIP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
    DAEMON_TEST_ARTIFACT="${STICKSLIP_DAEMON_TEST_ARTIFACT}")
  add_test(NAME daemon_config COMMAND test_daemon_config)
  set_tests_properties(daemon_config PROPERTIES TIMEOUT 60 LABELS daemon FIXTURES_REQUIRED daemon_artifact)
endif()

# The daemons' command lines (one file per well): stickslipd refuses a well without its artifact
# naming the command that makes it, before it opens the bus; plant_sim refuses a plant_sim.toml
# that still names the well, naming --well.
if(TARGET stickslipd)
  add_test(NAME daemon_cli_missing_artifact
    COMMAND $<TARGET_FILE:stickslipd> --config ${PROJECT_SOURCE_DIR}/config/stickslipd.toml
            --well ${PROJECT_SOURCE_DIR}/config/field-1200m.toml --artifact ${CMAKE_CURRENT_BINARY_DIR}/no-such-artifact)
  set_tests_properties(daemon_cli_missing_artifact PROPERTIES TIMEOUT 30 LABELS daemon
    PASS_REGULAR_EXPRESSION "no commissioning artifact for [^;]*field-1200m.toml; run `stickslip commission [^ ]*field-1200m.toml --out [^ ]*no-such-artifact`")
  # Without a model (a well commissioning refused) the optimizers cannot be asked for.
  add_test(NAME daemon_cli_no_model_optimizer
    COMMAND $<TARGET_FILE:stickslipd> --config ${PROJECT_SOURCE_DIR}/config/stickslipd.toml
            --well ${PROJECT_SOURCE_DIR}/config/field-1200m.toml --no-model --controller linear-mpc)
  set_tests_properties(daemon_cli_no_model_optimizer PROPERTIES TIMEOUT 30 LABELS daemon
    PASS_REGULAR_EXPRESSION "--controller: linear-mpc needs the well's reduced model, and --no-model runs without one")
  add_test(NAME daemon_cli_no_artifact
    COMMAND $<TARGET_FILE:stickslipd> --config ${PROJECT_SOURCE_DIR}/config/stickslipd.toml
            --well ${PROJECT_SOURCE_DIR}/config/field-1200m.toml)
  set_tests_properties(daemon_cli_no_artifact PROPERTIES TIMEOUT 30 LABELS daemon
    PASS_REGULAR_EXPRESSION "--artifact: required \\(or --no-model for a well commissioning refused\\)")
endif()
if(TARGET plant_sim)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/old_plant_sim.toml "well = \"thesis-1200m.toml\"\n")
  add_test(NAME daemon_cli_plant_sim_old_config
    COMMAND $<TARGET_FILE:plant_sim> --config ${CMAKE_CURRENT_BINARY_DIR}/old_plant_sim.toml
            --well ${PROJECT_SOURCE_DIR}/config/thesis-1200m.toml --duration 0.1)
  set_tests_properties(daemon_cli_plant_sim_old_config PROPERTIES TIMEOUT 30 LABELS daemon
    PASS_REGULAR_EXPRESSION "well: was replaced by `plant_sim --well WELL`")
endif()

# The model bank over depth and the model-mismatch check: the tick with the real solver in a
# closed loop with the CVODE plant, on a bank commissioned today (fixture, about 6 s).
if(TARGET stickslipd_core AND TARGET stickslip)
  set(MODEL_BANK_DIR ${CMAKE_CURRENT_BINARY_DIR}/model_bank)
  add_test(NAME daemon_model_bank_commission
    COMMAND $<TARGET_FILE:stickslip> commission ${PROJECT_SOURCE_DIR}/config/thesis-1200m.toml
            --depths 1400 --out ${MODEL_BANK_DIR} -q --no-plots)
  set_tests_properties(daemon_model_bank_commission PROPERTIES FIXTURES_SETUP model_bank
    TIMEOUT 300 LABELS daemon)
  add_executable(test_model_bank test_model_bank.cpp)
  target_link_libraries(test_model_bank PRIVATE stickslipd_core stickslip_plant stickslip_heap_hook
    stickslip_test_main $<TARGET_OBJECTS:stickslip_tick_probe>)
  add_dependencies(test_model_bank stickslip_tick_probe)
  target_include_directories(test_model_bank PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_model_bank PRIVATE BANK_DIR="${MODEL_BANK_DIR}")
  add_test(NAME daemon_model_bank COMMAND test_model_bank)
  set_tests_properties(daemon_model_bank PROPERTIES FIXTURES_REQUIRED model_bank TIMEOUT 300
    LABELS daemon)
endif()
