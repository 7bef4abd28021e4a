# The supervisor side of cellguardd (not real-time): control socket server and client, status model and
# its JSON, configuration reload checks, sd_notify and the service watchdog, signal handling.
add_library(cellguard_supervisor STATIC
  control_client.cpp
  control_protocol.cpp
  control_server.cpp
  daemon_status.cpp
  reload.cpp
  reload_outcome.cpp
  signal_set.cpp
  status_json.cpp
  supervisor_loop.cpp
  systemd_notifier.cpp
  watchdog.cpp
  yaml_compare.cpp
)
target_include_directories(cellguard_supervisor PUBLIC "${CMAKE_SOURCE_DIR}")
target_link_libraries(cellguard_supervisor
  PUBLIC cellguard_config yaml-cpp nlohmann_json::nlohmann_json
  PRIVATE cellguard_flags spdlog::spdlog PkgConfig::SYSTEMD)
