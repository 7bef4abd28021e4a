# The daemon's run-time: the real-time loops, the recorder and the supervisor wiring of cellguardd.
add_library(cellguard_runtime STATIC
  log_header.cpp
)
target_include_directories(cellguard_runtime PUBLIC "${CMAKE_SOURCE_DIR}")
target_link_libraries(cellguard_runtime PUBLIC cellguard_config cellguard_cyclelog PRIVATE cellguard_flags)

if(TARGET cellguard_rt AND TARGET cellguard_supervisor AND TARGET cellguard_handoff)
  add_library(cellguard_daemon STATIC
    control_loop.cpp
    daemon.cpp
    daemon_logger.cpp
    link_loop.cpp
    link_wire.cpp
    recorded_scans.cpp
    recorder.cpp
    sensor_loop.cpp
  )
  target_include_directories(cellguard_daemon PUBLIC "${CMAKE_SOURCE_DIR}")
  target_link_libraries(cellguard_daemon
    PUBLIC cellguard_runtime cellguard_rt cellguard_handoff cellguard_supervisor cellguard_plant cellguard_view cellguard_orca cellguard_egm cellguard_udp
           cellguard_daq cellguard_simdaq cellguard_simcell cellguard_sensing spdlog::spdlog
           PkgConfig::SYSTEMD
    PRIVATE cellguard_flags)

  add_executable(cellguardd ${CMAKE_SOURCE_DIR}/daemon/cellguardd.cpp)
  # The one Cobalt application of a Xenomai build (cmake/RealtimePlatform.cmake).
  target_link_libraries(cellguardd PRIVATE cellguard_daemon CLI11::CLI11 cellguard_flags cellguard_rt_application)
endif()
