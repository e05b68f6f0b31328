# Small shared pieces: errors naming the bad input, atomic file writes, config access, JSON output,
# content hashes.
add_library(stickslip_common STATIC
  src/atomic_file.cpp
  src/config_reader.cpp
  src/config_layers.cpp
  src/json_writer.cpp
  src/hash.cpp)
target_include_directories(stickslip_common PUBLIC include)
target_link_libraries(stickslip_common PUBLIC PkgConfig::TOMLPP)
