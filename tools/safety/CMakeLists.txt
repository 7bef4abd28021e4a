# The ISO/TS 15066 oracle (docs/safety-case.md): judges a run's records. Used by the summaries of
# `cellguard simulate`, `demo`, `replay` and `judge`; never by the daemon. Safe to include twice.
if(NOT TARGET cellguard_safety)
  add_library(cellguard_safety STATIC ${CMAKE_SOURCE_DIR}/tools/safety/iso15066_oracle.cpp)
  target_include_directories(cellguard_safety PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(cellguard_safety PUBLIC cellguard_cyclelog cellguard_control PRIVATE cellguard_flags)
endif()
