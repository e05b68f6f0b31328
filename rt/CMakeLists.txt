# The real-time runtime, below the bus and both daemons: clocks (monotonic, and its offset to the
# realtime clock the bus timestamps use), futex, fixed-rate loop, SPSC queue, periodic thread,
# real-time setup, latency histogram, sd_notify, and the solve arena that keeps NLopt's per-solve
# mallocs off the system heap. Depends on nothing of the project.
find_package(Threads REQUIRED)
add_library(stickslip_rt STATIC
  src/notify.cpp
  src/realtime.cpp
  src/histogram.cpp
  src/solve_arena.cpp)
target_include_directories(stickslip_rt PUBLIC include)
target_link_libraries(stickslip_rt PUBLIC Threads::Threads PkgConfig::SYSTEMD)

# The heap hook (malloc and friends, asking the solve arena first): an object library, linked into
# each executable that runs an NMPC (stickslipd, stickslip, the tests' allocation guard), so it is
# in the link whether or not anything names it. Sanitizers interpose malloc themselves: there the
# hook is left out, the arena stays unused, and NLopt allocates from the sanitizer's heap.
if(NOT (STICKSLIP_SANITIZE OR STICKSLIP_TSAN OR STICKSLIP_FUZZ))
  add_library(stickslip_heap_hook OBJECT src/heap_hook.cpp)
  target_link_libraries(stickslip_heap_hook PUBLIC stickslip_rt)
  set(STICKSLIP_HEAP_HOOK ON CACHE INTERNAL "the heap hook is built")
else()
  add_library(stickslip_heap_hook INTERFACE)
  set(STICKSLIP_HEAP_HOOK OFF CACHE INTERNAL "the heap hook is built")
endif()
