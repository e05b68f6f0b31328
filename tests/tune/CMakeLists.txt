# `stickslip tune`: the search space, the objective, the tuned TOML, and a short search that
# must beat the shipped impedance law.
add_executable(test_tune test_tune.cpp)
target_link_libraries(test_tune PRIVATE stickslip_tune stickslip_test_main)
add_test(NAME tune COMMAND test_tune)
set_tests_properties(tune PROPERTIES TIMEOUT 600 LABELS eval)
