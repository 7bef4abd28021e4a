cellguard_add_test(cli_test
  SOURCES cli_test.cpp
  LIBS cellguard_config nlohmann_json::nlohmann_json)
add_dependencies(cli_test cellguard)

cellguard_add_test(log_commands_test
  SOURCES log_commands_test.cpp
  LIBS cellguard_cyclelog cellguard_cli_plot)
add_dependencies(log_commands_test cellguard)

cellguard_add_test(demo_test TIMING
  SOURCES demo_test.cpp
  LIBS cellguard_cyclelog)
add_dependencies(demo_test cellguard)

cellguard_add_test(simulate_test SOURCES simulate_test.cpp LIBS)
add_dependencies(simulate_test cellguard)
target_include_directories(simulate_test PRIVATE ${CMAKE_SOURCE_DIR})

cellguard_add_test(replay_command_test
  SOURCES replay_command_test.cpp
  LIBS cellguard_cyclelog nlohmann_json::nlohmann_json)
add_dependencies(replay_command_test cellguard)
target_include_directories(replay_command_test PRIVATE ${CMAKE_SOURCE_DIR})

include(${CMAKE_SOURCE_DIR}/tools/replay/CMakeLists.txt)
cellguard_add_test(output_comparison_test SOURCES output_comparison_test.cpp LIBS cellguard_replay)

cellguard_add_test(sim_controller_command_test SOURCES sim_controller_command_test.cpp LIBS cellguard_config)
add_dependencies(sim_controller_command_test cellguard)
target_include_directories(sim_controller_command_test PRIVATE ${CMAKE_SOURCE_DIR})

# tools/xenomai-build-check needs a Xenomai source tree and is run by hand; here only its --help and its
# refusal of a missing or wrong source tree, which need no Xenomai.
set(_xenomai_check "${CMAKE_SOURCE_DIR}/tools/xenomai-build-check")
add_test(NAME xenomai_build_check.help COMMAND bash "${_xenomai_check}" --help)
set_tests_properties(xenomai_build_check.help PROPERTIES
  PASS_REGULAR_EXPRESSION "Usage: tools/xenomai-build-check \\[options\\] XENOMAI_SOURCE_DIR")
add_test(NAME xenomai_build_check.missing_source
  COMMAND bash -c "out=$(bash \"$0\" \"$1\" 2>&1); rc=$?; echo \"exit $rc: $out\"; [ $rc -eq 2 ]"
          "${_xenomai_check}" "${CMAKE_CURRENT_BINARY_DIR}/no-such-xenomai")
set_tests_properties(xenomai_build_check.missing_source PROPERTIES
  PASS_REGULAR_EXPRESSION "exit 2: tools/xenomai-build-check: .*/no-such-xenomai: not a directory")
add_test(NAME xenomai_build_check.not_a_xenomai_tree
  COMMAND bash -c "out=$(bash \"$0\" \"$1\" 2>&1); rc=$?; echo \"exit $rc: $out\"; [ $rc -eq 2 ]"
          "${_xenomai_check}" "${CMAKE_SOURCE_DIR}/docs")
set_tests_properties(xenomai_build_check.not_a_xenomai_tree PROPERTIES
  PASS_REGULAR_EXPRESSION "exit 2: .*/docs: not a Xenomai source tree")
