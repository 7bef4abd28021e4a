include(GoogleTest)

# cellguard_add_test(<name> SOURCES <files...> LIBS <targets...>)
# One GoogleTest binary, discovered by ctest. Tests find the repository through CELLGUARD_SOURCE_DIR.
function(cellguard_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} cellguard_flags GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE CELLGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             CELLGUARD_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60)
endfunction()

# Replaces the global allocation functions of the test binary that links it (see allocation_counter.hpp).
add_library(cellguard_test_allocation_counter OBJECT support/allocation_counter.cpp)
target_include_directories(cellguard_test_allocation_counter PUBLIC "${CMAKE_SOURCE_DIR}")
target_link_libraries(cellguard_test_allocation_counter PRIVATE cellguard_flags)

foreach(part control config labcomm sensing daq simcell simdaq orca egm udp tools)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt" AND NOT part IN_LIST CELLGUARD_EXCLUDE_PARTS)
    add_subdirectory(${part})
  endif()
endforeach()

if(CELLGUARD_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
