# Tests grouped by feature; each folder adds its own Catch2 executables and ctest entries.
add_library(stickslip_test_main STATIC test_main.cpp)
target_link_libraries(stickslip_test_main PUBLIC Catch2::Catch2)
target_compile_definitions(stickslip_test_main PUBLIC STICKSLIP_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}")

# Counting operator new for "allocates nothing" tests (see support/alloc_guard.hpp).
add_library(stickslip_alloc_guard STATIC support/alloc_guard.cpp)
target_include_directories(stickslip_alloc_guard PUBLIC support)

foreach(dir plant proto reduction control daemon fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
