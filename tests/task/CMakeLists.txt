cellguard_add_test(task_test
  SOURCES
    orientation_error_test.cpp
    pose_move_test.cpp
    task_trajectory_test.cpp
  LIBS cellguard_control)

# Its own binary: it replaces the global allocation functions.
cellguard_add_test(task_no_allocation_test
  SOURCES no_allocation_test.cpp
  LIBS cellguard_control cellguard_test_allocation_counter)
