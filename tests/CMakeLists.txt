include(GoogleTest)

# cellguard_add_test(<name> [TIMING] SOURCES <files...> LIBS <targets...>)
# One GoogleTest binary, discovered by ctest. Tests find the repository through CELLGUARD_SOURCE_DIR.
# TIMING: its tests time real-time loops on the host (label `timing`, RUN_SERIAL: never beside other
# tests; tools/run-tests runs them after the rest and may retry one of them once).
function(cellguard_add_test name)
  cmake_parse_arguments(T "TIMING" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} cellguard_flags GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE CELLGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             CELLGUARD_BINARY_DIR="${CMAKE_BINARY_DIR}")
  if(T_TIMING)
    gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS timing RUN_SERIAL ON)
  else()
    gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

# cellguard_add_fuzzer(<name> SOURCES <files...> INSTRUMENT <library> [LIBS <targets...>])
# A libFuzzer target, built only with CELLGUARD_FUZZ=ON and clang. The sources of the INSTRUMENT library are
# compiled into the target so that they carry the coverage instrumentation; address and undefined-behaviour
# sanitizers are on.
function(cellguard_add_fuzzer name)
  if(NOT CELLGUARD_FUZZ)
    return()
  endif()
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(WARNING "CELLGUARD_FUZZ needs clang; ${name} is not built")
    return()
  endif()
  cmake_parse_arguments(F "" "INSTRUMENT" "SOURCES;LIBS" ${ARGN})
  get_target_property(_dir ${F_INSTRUMENT} SOURCE_DIR)
  get_target_property(_sources ${F_INSTRUMENT} SOURCES)
  list(TRANSFORM _sources PREPEND "${_dir}/")
  add_executable(${name} ${F_SOURCES} ${_sources})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${F_LIBS} cellguard_flags)
  set(_sanitizers "fuzzer")
  if(NOT CELLGUARD_SANITIZE)
    string(APPEND _sanitizers ",address,undefined")
  endif()
  target_compile_options(${name} PRIVATE -fsanitize=${_sanitizers} -fno-omit-frame-pointer)
  target_link_options(${name} PRIVATE -fsanitize=${_sanitizers})
endfunction()

# Replaces the global allocation functions of the test binary that links it (see allocation_counter.hpp).
add_library(cellguard_test_allocation_counter OBJECT support/allocation_counter.cpp)
target_include_directories(cellguard_test_allocation_counter PUBLIC "${CMAKE_SOURCE_DIR}")
target_link_libraries(cellguard_test_allocation_counter PRIVATE cellguard_flags)

foreach(part control config controller task simulation labcomm sensing daq simcell simdaq orca egm udp cyclelog
             rt supervisor plant daemon systemd tools replay placement)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt" AND NOT part IN_LIST CELLGUARD_EXCLUDE_PARTS)
    add_subdirectory(${part})
  endif()
endforeach()

if(CELLGUARD_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
