# cellguardd integration tests over loopback with the simulated IRC5 (slow: each test runs a daemon for a
# few seconds; the whole folder takes about 30 s).
if(NOT TARGET cellguard_daemon)
  return()
endif()
include(${CMAKE_SOURCE_DIR}/tools/sim_controller/CMakeLists.txt)
include(${CMAKE_SOURCE_DIR}/tools/simulation/CMakeLists.txt)
include(${CMAKE_SOURCE_DIR}/tools/replay/CMakeLists.txt)

# Replaces the global allocation functions and counts per thread name (see thread_allocation_counter.hpp).
add_library(cellguard_test_thread_allocation_counter OBJECT ${CMAKE_SOURCE_DIR}/tests/support/thread_allocation_counter.cpp)
target_include_directories(cellguard_test_thread_allocation_counter PUBLIC "${CMAKE_SOURCE_DIR}")
target_link_libraries(cellguard_test_thread_allocation_counter PRIVATE cellguard_flags)

set(_daemon_test_libs cellguard_daemon cellguard_sim_controller cellguard_simulation Threads::Threads)

cellguard_add_test(link_loop_test TIMING
  SOURCES link_loop_test.cpp
  LIBS cellguard_daemon Threads::Threads)
cellguard_add_test(link_loop_egm_test TIMING
  SOURCES link_loop_egm_test.cpp
  LIBS cellguard_daemon cellguard_egm_proto Threads::Threads)
cellguard_add_test(sensor_loop_test
  SOURCES sensor_loop_test.cpp
  LIBS cellguard_daemon)
cellguard_add_test(control_overrun_test TIMING
  SOURCES control_overrun_test.cpp
  LIBS ${_daemon_test_libs})
cellguard_add_test(daemon_runtime_test TIMING
  SOURCES daemon_runtime_test.cpp
  LIBS ${_daemon_test_libs})
cellguard_add_test(daemon_replay_test TIMING
  SOURCES daemon_replay_test.cpp
  LIBS ${_daemon_test_libs} cellguard_replay)
add_dependencies(daemon_replay_test cellguard)
cellguard_add_test(daemon_allocation_test TIMING
  SOURCES daemon_allocation_test.cpp
  LIBS ${_daemon_test_libs} cellguard_test_thread_allocation_counter)
cellguard_add_test(daemon_process_test TIMING
  SOURCES cellguardd_process_test.cpp
  LIBS ${_daemon_test_libs} nlohmann_json::nlohmann_json)
add_dependencies(daemon_process_test cellguardd cellguard)
if(CELLGUARD_RT_XENOMAI)
  target_compile_definitions(daemon_process_test PRIVATE CELLGUARD_DAEMON_IS_COBALT_APPLICATION=1)
endif()


# An EGM controller written from ABB's field numbers in Python (its own wire routines, no generated code)
# drives the real cellguardd over loopback: answers, bumpless start, speed limits, a clean stop.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME egm_independent_peer
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/egm/independent_egm_peer.py
                 --daemon $<TARGET_FILE:cellguardd> --cellguard $<TARGET_FILE:cellguard>
                 --config ${CMAKE_SOURCE_DIR}/config/cellguard.yaml --seconds 8)
set_tests_properties(egm_independent_peer PROPERTIES LABELS timing RUN_SERIAL TRUE TIMEOUT 120)
