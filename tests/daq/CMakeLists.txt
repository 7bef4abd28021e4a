# DAQ sources: acquisition logic against the fake comedilib, the real comedilib seam, replay.
add_library(cellguard_daq_fake STATIC fake_comedi.cpp)
target_include_directories(cellguard_daq_fake PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cellguard_daq_fake PUBLIC cellguard_daq PRIVATE cellguard_flags)

cellguard_add_test(daq_test
  SOURCES
    scan_assembler_test.cpp
    range_selection_test.cpp
    conversion_test.cpp
    lag_monitor_test.cpp
    comedi_setup_test.cpp
    comedi_read_test.cpp
    replay_scan_source_test.cpp
    comedilib_api_test.cpp
  LIBS cellguard_daq cellguard_daq_fake)

# Separate binary: it replaces the global operator new to count heap allocations.
cellguard_add_test(daq_no_allocation_test
  SOURCES no_allocation_test.cpp
  LIBS cellguard_daq cellguard_daq_fake cellguard_test_allocation_counter)

if(CELLGUARD_BUILD_BENCHMARKS)
  add_executable(bench_daq bench_daq.cpp)
  target_link_libraries(bench_daq PRIVATE cellguard_daq cellguard_daq_fake cellguard_flags benchmark::benchmark)
endif()
