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

cellguard_add_test(simulate_test SOURCES simulate_test.cpp LIBS cellguard_cyclelog)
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

# tools/random-scenarios: the same seed writes the same files, another seed other files, and every file is a
# scenario the simulator accepts (loaded and run for a moment with the shipped cell).
set(_random_dir "${CMAKE_CURRENT_BINARY_DIR}/random-scenarios")
add_test(NAME random_scenarios.valid_and_reproducible
  COMMAND bash -c [=[
    set -e
    rm -rf "$1"; mkdir -p "$1"
    "$2" --count 7 --seed 5 --out "$1/a" 2>/dev/null
    "$2" --count 7 --seed 5 --out "$1/b" 2>/dev/null
    "$2" --count 7 --seed 6 --out "$1/c" 2>/dev/null
    diff -r "$1/a" "$1/b"
    strip() { grep -v -e '^#' -e '^name:' -e '^description:' "$1"; }
    for f in "$1"/a/*.yaml; do
      other="$1/c/$(basename "$f" | sed 's/-5-/-6-/')"
      if [ "$(strip "$f")" = "$(strip "$other")" ]; then echo "seed 6 wrote $f again"; exit 1; fi
    done
    # Two of them for long enough that their people walk in (the others load and start).
    n=0
    for f in "$1"/a/*.yaml; do
      n=$((n + 1)); duration=0.4; [ $n -le 2 ] && duration=30
      "$3" simulate --scenario "$f" --duration $duration --out "$1/run.cglog" --quiet >/dev/null
    done
    echo "7 random scenarios valid"
  ]=] _ "${_random_dir}" "${CMAKE_SOURCE_DIR}/tools/random-scenarios" "$<TARGET_FILE:cellguard>")
set_tests_properties(random_scenarios.valid_and_reproducible PROPERTIES
  PASS_REGULAR_EXPRESSION "7 random scenarios valid")
add_test(NAME random_scenarios.refuses_a_bad_count
  COMMAND bash -c "out=$(\"$0\" --count 0 --out \"$1\" 2>&1); rc=$?; echo \"exit $rc: $out\"; [ $rc -eq 2 ]"
          "${CMAKE_SOURCE_DIR}/tools/random-scenarios" "${_random_dir}/bad")
set_tests_properties(random_scenarios.refuses_a_bad_count PROPERTIES
  PASS_REGULAR_EXPRESSION "exit 2: .*--count: must be 1-10000")

cellguard_add_test(judge_command_test
  SOURCES judge_command_test.cpp
  LIBS cellguard_cyclelog nlohmann_json::nlohmann_json)
add_dependencies(judge_command_test cellguard)
target_include_directories(judge_command_test PRIVATE ${CMAKE_SOURCE_DIR})

# tools/behaviour-table's safety-case tables (issue 26): the judge's figures per run and pooled and the
# criteria of "Done when", with a stand-in judge whose JSON the test chooses (simulate and export real).
add_test(NAME behaviour_table.safety_case
  COMMAND python3 "${CMAKE_CURRENT_SOURCE_DIR}/behaviour_table_test.py"
          "${CMAKE_SOURCE_DIR}/tools/behaviour-table" "$<TARGET_FILE:cellguard>")
set_tests_properties(behaviour_table.safety_case PROPERTIES TIMEOUT 300)
