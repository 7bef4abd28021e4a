# DAQ sources: the scan source interface, the Comedi backend (behind the ComediApi seam) and replay.
add_library(cellguard_daq STATIC
  daq_error.cpp
  monotonic_clock.cpp
  range_selection.cpp
  scan_assembler.cpp
  comedi_scan_source.cpp
  comedilib_api.cpp
  replay_scan_source.cpp)
target_include_directories(cellguard_daq PUBLIC ${CMAKE_SOURCE_DIR})
# comedilib stays private: only comedilib_api.cpp includes it, no header exposes it.
target_link_libraries(cellguard_daq PRIVATE PkgConfig::COMEDI cellguard_flags)
