# stickslip_hil: the process harness behind `stickslip hil`, `soak` and `faults` -- the launcher
# of candump + stickslipd + plant_sim, the vcan re-exec, the log readers, the HIL run, the soak
# and the fault suites (src/faults/, one file per kind of fault).
file(GLOB HIL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/faults/*.cpp)
add_library(stickslip_hil STATIC ${HIL_SOURCES})
target_include_directories(stickslip_hil PUBLIC include PRIVATE src)
target_link_libraries(stickslip_hil PUBLIC stickslip_rig stickslip_plant stickslip_proto stickslip_common)
# stickslipd's config (its [guard] and baseline) and speed guard, to judge its trips.
target_link_libraries(stickslip_hil PUBLIC stickslipd_core)
target_link_libraries(stickslip_hil PRIVATE nlohmann_json::nlohmann_json)
foreach(lib stickslip_eval stickslip_control stickslip_model)
  if(TARGET ${lib})
    target_link_libraries(stickslip_hil PUBLIC ${lib})
  endif()
endforeach()
