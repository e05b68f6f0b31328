# Small shared pieces: errors naming the bad input, atomic file writes, config access, JSON output,
# the solve arena that keeps NLopt's per-solve mallocs off the system heap.
add_library(stickslip_common STATIC
  src/solve_arena.cpp
  src/atomic_file.cpp
  src/config_reader.cpp
  src/json_writer.cpp
  src/hash.cpp)
target_include_directories(stickslip_common PUBLIC include)
target_link_libraries(stickslip_common PUBLIC PkgConfig::TOMLPP)

# The heap hook (malloc and friends, asking the solve arena first): an object library, linked into
# each executable that runs an NMPC (stickslipd, stickslip, the tests' allocation guard), so it is
# in the link whether or not anything names it. Sanitizers interpose malloc themselves: there the
# hook is left out, the arena stays unused, and NLopt allocates from the sanitizer's heap.
if(NOT (STICKSLIP_SANITIZE OR STICKSLIP_TSAN OR STICKSLIP_FUZZ))
  add_library(stickslip_heap_hook OBJECT src/heap_hook.cpp)
  target_link_libraries(stickslip_heap_hook PUBLIC stickslip_common)
  set(STICKSLIP_HEAP_HOOK ON CACHE INTERNAL "the heap hook is built")
else()
  add_library(stickslip_heap_hook INTERFACE)
  set(STICKSLIP_HEAP_HOOK OFF CACHE INTERNAL "the heap hook is built")
endif()
