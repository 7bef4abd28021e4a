# Real-time platform layer: memory locking, SCHED_FIFO threads with affinity, absolute-deadline pacing,
# per-thread statistics, the wake-up signal between threads. The platform (CELLGUARD_RT=posix|xenomai) comes from cmake/RealtimePlatform.cmake.
include("${CMAKE_SOURCE_DIR}/cmake/RealtimePlatform.cmake")

add_library(cellguard_rt STATIC
  latency_histogram.cpp
  mode_switches.cpp
  periodic_pacer.cpp
  realtime_setup.cpp
  thread_stats.cpp
  wake_signal.cpp
)
target_include_directories(cellguard_rt PUBLIC "${CMAKE_SOURCE_DIR}")
target_link_libraries(cellguard_rt PUBLIC cellguard_handoff cellguard_daq cellguard_rt_platform Threads::Threads
                                   PRIVATE cellguard_flags)
