include(${CMAKE_SOURCE_DIR}/tools/simulation/CMakeLists.txt)
cellguard_add_test(simulation_table_one SOURCES table_one_test.cpp scenario_run.cpp
                   LIBS cellguard_simulation)
