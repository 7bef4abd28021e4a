# Plant interfaces: the Prometheus text, the metrics server against curl, the MQTT publisher against a
# mosquitto broker started by the test (curl, mosquitto and mosquitto-clients: tools/install-deps).
cellguard_add_test(plant_test
  SOURCES prometheus_text_test.cpp metrics_server_test.cpp mqtt_publisher_test.cpp
  LIBS cellguard_plant cellguard_supervisor Threads::Threads nlohmann_json::nlohmann_json)
