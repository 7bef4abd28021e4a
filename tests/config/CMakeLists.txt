cellguard_add_test(config_test
  SOURCES cell_config_test.cpp detection_test.cpp cell_model_detection_test.cpp
  LIBS cellguard_config)

cellguard_add_test(daemon_config_test
  SOURCES daemon_config_test.cpp
  LIBS cellguard_config)

cellguard_add_test(config_controller_test
  SOURCES controller_config_test.cpp task_config_test.cpp task_reachability_test.cpp
  LIBS cellguard_config)

cellguard_add_test(daq_wiring_test
  SOURCES daq_wiring_test.cpp
  LIBS cellguard_config)
