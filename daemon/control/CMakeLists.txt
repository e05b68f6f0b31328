# Controllers and estimators: baselines, EKF, NMPC/linear MPC (NLopt SLSQP). The offline closed
# loop that runs them on the full-order plant is tools/eval.
file(GLOB CONTROL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(stickslip_control STATIC ${CONTROL_SOURCES})
target_include_directories(stickslip_control PUBLIC include)
target_link_libraries(stickslip_control PUBLIC stickslip_model stickslip_plant_model stickslip_rt stickslip_common
                      PRIVATE NLopt::nlopt)
# The NMPC's inner loop (tens of RK4 sweeps per solve): -O3 unrolls and vectorises the
# fixed-size kernels; measured with `stickslip bench nmpc`.
# The fuzz build (clang, ASan+UBSan+coverage) needs neither -O3 nor full debug info here, and with
# both this one file took 174 s to compile, against 87 s at -O2 with line tables (enough for the
# sanitizers' file:line), 12-17.
if(STICKSLIP_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")  # a g++ fuzz configure builds no fuzzers
  set_source_files_properties(src/shooting.cpp PROPERTIES COMPILE_OPTIONS "-gline-tables-only")
else()
  set_source_files_properties(src/shooting.cpp PROPERTIES COMPILE_OPTIONS "-O3")
endif()
