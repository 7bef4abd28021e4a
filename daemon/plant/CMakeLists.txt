# Plant interfaces of cellguardd, off the real-time path and off by default: Prometheus text metrics on a
# local HTTP port (Boost.Beast) and retained MQTT topics (libmosquitto), both fed by the supervisor.
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)
add_library(cellguard_plant STATIC
  metrics_server.cpp
  mqtt_publisher.cpp
  prometheus_text.cpp
)
target_include_directories(cellguard_plant PUBLIC "${CMAKE_SOURCE_DIR}")
target_link_libraries(cellguard_plant
  PUBLIC cellguard_supervisor
  PRIVATE cellguard_flags Boost::system Threads::Threads PkgConfig::MOSQUITTO nlohmann_json::nlohmann_json)
