# The real-time runtime: fixed-rate loop, SPSC queue, histogram; sd_notify and the watchdog.
add_executable(test_runtime test_runtime.cpp)
target_link_libraries(test_runtime PRIVATE stickslip_rt stickslip_test_main)
add_test(NAME rt_runtime COMMAND test_runtime)
set_tests_properties(rt_runtime PROPERTIES TIMEOUT 60 LABELS rt)

add_executable(test_notify test_notify.cpp)
target_link_libraries(test_notify PRIVATE stickslip_rt stickslip_test_main)
add_test(NAME rt_notify COMMAND test_notify)
set_tests_properties(rt_notify PROPERTIES TIMEOUT 60 LABELS rt)
