# Real-time infrastructure of stickslipd (and plant_sim): fixed-rate loop, SPSC queues to the
# logging thread, sd_notify. (stickslipd's supervisor on top of it: daemon/app.)
find_package(Threads REQUIRED)
add_library(stickslip_runtime STATIC
  src/notify.cpp
  src/realtime.cpp
  src/histogram.cpp)
target_include_directories(stickslip_runtime PUBLIC include)
target_link_libraries(stickslip_runtime PUBLIC Threads::Threads PkgConfig::SYSTEMD)
