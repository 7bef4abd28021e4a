include(GoogleTest)

# The suites of the sanitizer builds (presets asan and tsan, both run by tools/run-tests and so by CI),
# declared here only. A sanitizer build builds these suites (target cellguard_sanitized_suites) and
# registers only them, with the label `sanitize`; every other suite is left out of it.
# address (ASan + UBSan): the unit suites. The closed-loop simulation suites (minutes each under ASan) and
# the simulated cell's and DAQ's, the task reachability checks (inverse kinematics over every task), the
# command-line tools' tests (they run the cellguard executable, i.e. the same simulations) and the suites
# that time real-time loops stay with the default build: CI's time.
set(CELLGUARD_SANITIZED_SUITES_address
  handoff_test rt_test rt_no_allocation_test labcomm_test orca_test egm_test cyclelog_test sensing_test daq_test
  supervisor_status_test supervisor_control_socket_test supervisor_reload_test supervisor_systemd_test
  supervisor_signal_test config_test daemon_config_test control_test controller_test task_test plant_test)
# thread (TSan): the concurrent parts (hand-offs, wake signal, the supervisor's socket, signals and
# reload, the link loop and the three-thread daemon), with their tests.
set(CELLGUARD_SANITIZED_SUITES_thread
  handoff_test rt_test supervisor_control_socket_test supervisor_reload_test supervisor_signal_test
  link_loop_test daemon_runtime_test)
# Under ThreadSanitizer the computation each thread does on its own data (the controller's and the simulated
# cell's arithmetic) is not instrumented: it shares nothing between threads but what the instrumented
# hand-offs carry, and instrumented it takes longer than the link's 1.5 ms answer deadline, so the daemon
# would never command.
if(CELLGUARD_SANITIZE STREQUAL "thread")
  set_target_properties(cellguard_control cellguard_simcell PROPERTIES CELLGUARD_TSAN_UNINSTRUMENTED ON)
endif()
# A gtest filter of a suite under one sanitizer (CELLGUARD_SANITIZED_FILTER_<sanitizer>_<suite>; without
# one, all its tests). A suite labelled TIMING needs one: the tests whose checks tolerate the sanitizer's
# slowdown (no bound on a loop's latency, only on what it does).
# TSan delays a signal to the thread's next intercepted call and merges those of one number (the mode
# switch counts), and its per-thread state takes the stack that a pre-fault of a 256 KiB stack touches.
set(CELLGUARD_SANITIZED_FILTER_thread_rt_test "-ModeSwitches.*:RealtimeSetup.PrefaultedStackTakesNoPageFaultsLater")
# The link loop's tests without the two that bound latencies (answers within the period under a junk
# flood; the comm timeout at 20 ms).
set(CELLGUARD_SANITIZED_FILTER_thread_link_loop_test
    "-LinkLoop.AJunkFloodFromAnotherPortLeavesEveryStateAnsweredInTime:LinkLoop.TheCommTimeoutIsDecidedAtTheConfiguredTwentyMilliseconds")
# The daemon's tests of what its threads do together (reloads beside status requests and the control
# thread, a stranger's datagrams, DAQ faults, start-up failures, the replay source), not of their latency.
set(CELLGUARD_SANITIZED_FILTER_thread_daemon_runtime_test
    "DaemonRuntimeTest.ReloadAppliesAValidFileAndRejectsATypoWhileCommanding:DaemonRuntimeTest.ConcurrentReloadsReachTheControlThread:DaemonRuntimeTest.AStrangerOnASecondPortCannotTakeOverOrEndTheSession:DaemonRuntimeTest.DaqTimeoutsAreRiddenOutAndALostDaqIsANamedFaultWithoutWatchdogPings:DaemonRuntimeTest.ADaqThatDoesNotStartEndsRunWithAnErrorAndNoThreadLeft:DaemonRuntimeTest.AThrowAfterTheThreadsStartedStopsAndJoinsThem:DaemonRuntimeTest.ReplaySourceFeedsTheRecordedCountsInOrder:DaemonRuntimeTest.AReplayFileThatIsNotALogIsAConfigurationError")
if(CELLGUARD_SANITIZE)
  add_custom_target(cellguard_sanitized_suites)
endif()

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
  set(_labels "")
  set(_filter "")
  if(CELLGUARD_SANITIZE)
    if(NOT name IN_LIST CELLGUARD_SANITIZED_SUITES_${CELLGUARD_SANITIZE})
      set_target_properties(${name} PROPERTIES EXCLUDE_FROM_ALL ON)
      return()
    endif()
    add_dependencies(cellguard_sanitized_suites ${name})
    list(APPEND _labels sanitize)
    set(_filter_variable CELLGUARD_SANITIZED_FILTER_${CELLGUARD_SANITIZE}_${name})
    if(T_TIMING AND NOT DEFINED ${_filter_variable})
      message(FATAL_ERROR "${name}: a TIMING suite of a sanitizer build needs ${_filter_variable}")
    endif()
    if(DEFINED ${_filter_variable})
      set(_filter TEST_FILTER "${${_filter_variable}}")
    endif()
    if(CELLGUARD_SANITIZE STREQUAL "thread")
      # Without the real-time privileges, as on a development host: the daemon runs degraded (no
      # mlockall, which would lock the sanitizer's shadow memory; SCHED_OTHER, as the sanitizer's
      # runtime, whose locks spin, needs).
      set_target_properties(${name} PROPERTIES CROSSCOMPILING_EMULATOR
        "setpriv;--bounding-set=-ipc_lock,-sys_nice;--inh-caps=-ipc_lock,-sys_nice")
    endif()
  endif()
  # Under a sanitizer the filtered tests of a TIMING suite must pass as they are: not labelled `timing`
  # (never retried), but still run one at a time.
  set(_serial "")
  if(T_TIMING)
    set(_serial RUN_SERIAL ON)
    if(NOT CELLGUARD_SANITIZE)
      list(APPEND _labels timing)
    endif()
  endif()
  if(_labels)
    set(_properties PROPERTIES LABELS "${_labels}" ${_serial})
  else()
    set(_properties "")
  endif()
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       ${_filter} ${_properties})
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
  if(NOT CELLGUARD_SANITIZE STREQUAL "address")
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
             rt supervisor plant view daemon systemd tools replay placement safety)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt" AND NOT part IN_LIST CELLGUARD_EXCLUDE_PARTS)
    add_subdirectory(${part})
  endif()
endforeach()

if(CELLGUARD_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# The independent stall witness tools/run-tests runs beside the timing tests (see the program's header).
add_executable(stall_witness support/stall_witness.cpp)
target_link_libraries(stall_witness PRIVATE cellguard_flags)
