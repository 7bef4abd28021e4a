# Simulated DAQ backend: one binary; no_allocation_test.cpp replaces operator new for all of it.
cellguard_add_test(simdaq_test
  SOURCES
    simulated_scan_source_test.cpp
    wiring_noise_test.cpp
    pacing_test.cpp
    no_allocation_test.cpp
  LIBS cellguard_simdaq cellguard_config cellguard_test_allocation_counter)
