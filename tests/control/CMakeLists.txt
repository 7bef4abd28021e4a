cellguard_add_test(control_test
  SOURCES danger_field_test.cpp
  LIBS cellguard_control Boost::headers)
