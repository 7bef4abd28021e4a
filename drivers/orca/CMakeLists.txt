# ORCA-style controller link (daemon side): samples, link state machine, quality, LabComm glue. No sockets.
add_library(cellguard_orca STATIC
  daemon_codec.cpp
  session_rules.cpp
  link_config.cpp
  link_quality.cpp
  link_status.cpp
  speed_limit.cpp)
target_include_directories(cellguard_orca PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_features(cellguard_orca PUBLIC cxx_std_20)
target_link_libraries(cellguard_orca PUBLIC cellguard_labcomm PRIVATE cellguard_flags)
