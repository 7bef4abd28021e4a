cellguard_add_test(config_test
  SOURCES cell_config_test.cpp detection_test.cpp
  LIBS cellguard_config)
