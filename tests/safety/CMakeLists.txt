include(${CMAKE_SOURCE_DIR}/tools/safety/CMakeLists.txt)
cellguard_add_test(safety_oracle_test SOURCES iso15066_oracle_test.cpp LIBS cellguard_safety)
