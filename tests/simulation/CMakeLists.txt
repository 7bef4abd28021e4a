include(${CMAKE_SOURCE_DIR}/tools/simulation/CMakeLists.txt)
cellguard_add_test(simulation_table_one SOURCES table_one_test.cpp scenario_run.cpp
                   LIBS cellguard_simulation)
cellguard_add_test(run_summary_test SOURCES run_summary_test.cpp LIBS cellguard_simulation)

# The behaviour acceptance test (every scenario of config/scenarios/, empty cell and with people, two seeds).
# Registered by hand rather than with cellguard_add_test to label its tests "acceptance"
# (ctest -L acceptance runs them, ctest -LE acceptance leaves them out); otherwise the same set-up.
add_executable(simulation_behaviour behaviour_test.cpp)
target_link_libraries(simulation_behaviour PRIVATE cellguard_simulation cellguard_flags GTest::gtest
                                                   GTest::gtest_main)
target_compile_definitions(simulation_behaviour PRIVATE CELLGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                        CELLGUARD_BINARY_DIR="${CMAKE_BINARY_DIR}")
gtest_discover_tests(simulation_behaviour TEST_PREFIX "simulation_behaviour." DISCOVERY_MODE PRE_TEST
                     DISCOVERY_TIMEOUT 60 PROPERTIES LABELS acceptance TIMEOUT 300)
