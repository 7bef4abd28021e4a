# Hand-offs and the real-time platform layer.
cellguard_add_test(handoff_test
  SOURCES latest_value_test.cpp spsc_ring_test.cpp snapshot_test.cpp
  LIBS cellguard_handoff Threads::Threads)

cellguard_add_test(rt_test
  SOURCES periodic_pacer_test.cpp thread_stats_test.cpp realtime_setup_test.cpp wake_signal_test.cpp
          mode_switches_test.cpp
  LIBS cellguard_rt)

# Separate binary: it replaces the global allocation functions to count heap allocations.
cellguard_add_test(rt_no_allocation_test
  SOURCES no_allocation_test.cpp
  LIBS cellguard_rt cellguard_test_allocation_counter)

# The CELLGUARD_RT option, configured in a small project that includes only the platform module.
set(_platform_check "${CMAKE_CURRENT_SOURCE_DIR}/platform/check_platform.cmake")
foreach(case missing_sdk invalid_value posix fake_sdk)
  add_test(NAME rt_platform.${case}
           COMMAND ${CMAKE_COMMAND} -DCASE=${case} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/platform_${case} -DCMAKE_GENERATOR=${CMAKE_GENERATOR}
                   -DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
                   -P ${_platform_check})
endforeach()

if(CELLGUARD_BUILD_BENCHMARKS)
  add_executable(bench_handoff ${CMAKE_SOURCE_DIR}/tests/benchmarks/bench_handoff.cpp)
  target_link_libraries(bench_handoff PRIVATE cellguard_handoff cellguard_flags benchmark::benchmark
                                              Threads::Threads)
endif()
