cellguard_add_test(control_test
  SOURCES
    contact_limits_test.cpp
    danger_field_test.cpp
    field_properties_test.cpp
    kinematics_test.cpp
    robot_model_test.cpp
  LIBS cellguard_control Boost::headers)

# Its own binary: it replaces the global allocation functions.
cellguard_add_test(control_no_allocation_test
  SOURCES no_allocation_test.cpp
  LIBS cellguard_config cellguard_test_allocation_counter)
