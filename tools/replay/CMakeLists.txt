# Replay of cycle logs (docs/replay.md): the controller over the recorded inputs, compared with the recorded
# outputs. Used by `cellguard replay` and the replay tests. Safe to include twice.
if(NOT TARGET cellguard_replay)
  add_library(cellguard_replay STATIC
    ${CMAKE_SOURCE_DIR}/tools/replay/log_replay.cpp
    ${CMAKE_SOURCE_DIR}/tools/replay/output_comparison.cpp
    ${CMAKE_SOURCE_DIR}/tools/replay/record_input.cpp
    ${CMAKE_SOURCE_DIR}/tools/replay/recorded_config.cpp)
  target_include_directories(cellguard_replay PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(cellguard_replay PUBLIC cellguard_cyclelog cellguard_control PRIVATE cellguard_config cellguard_flags)
endif()
