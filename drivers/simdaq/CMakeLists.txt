# The simulated DAQ backend: a ScanSource that computes the counts of the simulated cell at the robot's
# latest joint state, paced like the board or free-running for the offline simulator.
add_library(cellguard_simdaq STATIC
  joint_state_provider.cpp
  simulated_scan_source.cpp)
target_include_directories(cellguard_simdaq PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(cellguard_simdaq PUBLIC cellguard_daq cellguard_simcell PRIVATE cellguard_flags)
