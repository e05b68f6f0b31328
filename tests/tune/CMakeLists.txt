# `stickslip tune`: the search space, the objective, the tuned TOML, and a short search that
# must beat the shipped impedance law; the linear MPC's cure on the preset commissioned now.
add_executable(test_tune test_tune.cpp test_linear_mpc.cpp)
target_link_libraries(test_tune PRIVATE stickslip_tune stickslip_test_main)
# The preset as commissioned by the daemon_artifact fixture (tests/system/CMakeLists.txt).
set(PRESET_ARTIFACT ${CMAKE_BINARY_DIR}/tests/system/vcan/commission)
target_compile_definitions(test_tune PRIVATE PRESET_ARTIFACT="${PRESET_ARTIFACT}")
add_test(NAME tune COMMAND test_tune "~[linear-mpc]")
set_tests_properties(tune PROPERTIES TIMEOUT 600 LABELS eval)
add_test(NAME tune_linear_mpc COMMAND test_tune "[linear-mpc]")
set_tests_properties(tune_linear_mpc PROPERTIES FIXTURES_REQUIRED daemon_artifact TIMEOUT 300
                     LABELS eval)
