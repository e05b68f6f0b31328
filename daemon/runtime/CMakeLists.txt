# stickslipd's supervisor pieces: the solver deadline worker, fallback policy, mode state machine,
# phase lock (on the real-time runtime in rt/).
add_library(stickslip_runtime STATIC src/state_machine.cpp)
target_include_directories(stickslip_runtime PUBLIC include)
target_link_libraries(stickslip_runtime PUBLIC stickslip_rt)
