# `stickslip tune`: a baseline's own parameters searched over eval's main scenario set with
# NLopt's derivative-free methods (DIRECT-L globally, then BOBYQA locally), written as a tuned
# controllers TOML and a report. Offline, on eval's closed loop.
file(GLOB TUNE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(stickslip_tune STATIC ${TUNE_SOURCES})
target_include_directories(stickslip_tune PUBLIC include)
target_link_libraries(stickslip_tune PUBLIC stickslip_eval PRIVATE NLopt::nlopt)
