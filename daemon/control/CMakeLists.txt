# Controllers and estimators: baselines, EKF, NMPC/linear MPC (NLopt SLSQP). The offline closed
# loop that runs them on the full-order plant is tools/eval.
file(GLOB CONTROL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(stickslip_control STATIC ${CONTROL_SOURCES})
target_include_directories(stickslip_control PUBLIC include)
target_link_libraries(stickslip_control PUBLIC stickslip_model stickslip_plant_model stickslip_rt stickslip_common
                      PRIVATE NLopt::nlopt)
# The NMPC's inner loop (tens of RK4 sweeps per solve): -O3 unrolls and vectorises the
# fixed-size kernels; measured with `stickslip bench nmpc`. They are one translation unit per
# order (shooting_fixed_r<N>.cpp) so a build compiles them side by side: in one file the 56
# kernels took 248 s of g++ (12-20).
# The fuzz build (clang, ASan+UBSan+coverage) builds only the dynamic kernel (the same
# arithmetic): the fixed ones cost it minutes and its fuzzers do not test their sizes.
file(GLOB SHOOTING_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/shooting*.cpp)
if(STICKSLIP_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")  # a g++ fuzz configure builds no fuzzers
  set_source_files_properties(${SHOOTING_SOURCES} PROPERTIES COMPILE_OPTIONS "-gline-tables-only")
  target_compile_definitions(stickslip_control PRIVATE STICKSLIP_SHOOTING_FIXED_KERNELS=0)
else()
  set_source_files_properties(${SHOOTING_SOURCES} PROPERTIES COMPILE_OPTIONS "-O3")
endif()
