# The cycle log: format round trip, truncation, foreign files, rotation, write errors.
cellguard_add_test(cyclelog_test
  SOURCES cyclelog_test.cpp compressed_log_test.cpp
  LIBS cellguard_cyclelog)

# Separate binary: it replaces the global allocation functions to count heap allocations.
cellguard_add_test(cyclelog_no_allocation_test
  SOURCES no_allocation_test.cpp
  LIBS cellguard_cyclelog cellguard_test_allocation_counter)
