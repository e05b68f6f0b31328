# Offline command-line program `stickslip` (sim, linearize, bench, commission, eval, ...).
# Each subcommand lives in its own file and registers itself in main.cpp.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/reduction/CMakeLists.txt)
  add_subdirectory(reduction)
endif()
add_subdirectory(hil)
file(GLOB STICKSLIP_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stickslip/*.cpp)
add_executable(stickslip ${STICKSLIP_CLI_SOURCES})
target_link_libraries(stickslip PRIVATE stickslip_hil stickslip_plant stickslip_proto stickslip_heap_hook CLI11::CLI11)
foreach(lib stickslip_reduction stickslip_control)
  if(TARGET ${lib})
    target_link_libraries(stickslip PRIVATE ${lib})
  endif()
endforeach()
