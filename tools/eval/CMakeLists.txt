# Offline evaluation: the in-process closed loop (the full-order plant on CVODE against a
# controller at its own period), its KPIs, trace I/O and the scenario sets of `stickslip eval`.
# Kept out of the controller library so that stickslipd does not link CVODE.
file(GLOB EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(stickslip_eval STATIC ${EVAL_SOURCES})
target_include_directories(stickslip_eval PUBLIC include)
target_link_libraries(stickslip_eval PUBLIC stickslip_control stickslip_plant stickslip_model
                      stickslip_common stickslip_proto)
# stickslipd's speed guard (a header of its supervisor), counted over every run.
target_link_libraries(stickslip_eval PUBLIC stickslipd_supervisor)
