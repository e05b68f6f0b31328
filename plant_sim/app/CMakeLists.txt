# The plant_sim daemon: the rig (plant + drive watchdog + HIL driller panel) on the CAN bus.
add_library(stickslip_rig STATIC src/scenario.cpp src/rig.cpp)
target_include_directories(stickslip_rig PUBLIC include)
target_link_libraries(stickslip_rig PUBLIC stickslip_plant stickslip_proto stickslip_common)

add_executable(plant_sim src/main.cpp)
target_link_libraries(plant_sim PRIVATE stickslip_rig stickslip_rt CLI11::CLI11)
set_target_properties(plant_sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS plant_sim RUNTIME DESTINATION bin)
