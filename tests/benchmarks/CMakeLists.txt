# Benchmarks print figures and ratios against baselines run in the same process.
add_executable(bench_field bench_field.cpp)
target_link_libraries(bench_field PRIVATE cellguard_config cellguard_flags benchmark::benchmark orocos-kdl)
target_compile_definitions(bench_field PRIVATE CELLGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(bench_controller bench_controller.cpp)
target_link_libraries(bench_controller PRIVATE cellguard_config cellguard_flags benchmark::benchmark)
target_compile_definitions(bench_controller PRIVATE CELLGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

include(${CMAKE_SOURCE_DIR}/tools/simulation/CMakeLists.txt)
add_executable(bench_simulate bench_simulate.cpp)
target_link_libraries(bench_simulate PRIVATE cellguard_simulation cellguard_cyclelog cellguard_flags
                                             benchmark::benchmark)
target_compile_definitions(bench_simulate PRIVATE CELLGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

include(${CMAKE_SOURCE_DIR}/tools/placement/CMakeLists.txt)
add_executable(bench_placement bench_placement.cpp)
target_link_libraries(bench_placement PRIVATE cellguard_placement cellguard_config cellguard_flags benchmark::benchmark)
target_compile_definitions(bench_placement PRIVATE CELLGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Measurement programs that tools/bench runs and compares with their baselines (docs/performance.md).
add_executable(bench_loop_timing bench_loop_timing.cpp)
target_link_libraries(bench_loop_timing PRIVATE cellguard_rt cellguard_flags)

include(${CMAKE_SOURCE_DIR}/tools/sim_controller/CMakeLists.txt)
add_executable(bench_round_trip bench_round_trip.cpp)
target_link_libraries(bench_round_trip PRIVATE cellguard_daemon cellguard_sim_controller cellguard_simulation
                                               cellguard_cyclelog cellguard_test_thread_allocation_counter
                                               nlohmann_json::nlohmann_json cellguard_flags Threads::Threads)
target_compile_definitions(bench_round_trip PRIVATE CELLGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(bench_scale bench_scale.cpp)
target_link_libraries(bench_scale PRIVATE cellguard_config cellguard_simulation cellguard_cyclelog cellguard_rt
                                          nlohmann_json::nlohmann_json cellguard_flags)
target_compile_definitions(bench_scale PRIVATE CELLGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# tools/bench --quick: every part runs and prints its rows (not the figures). RUN_SERIAL: it loads a core
# with stress-ng and runs SCHED_FIFO loops, which would disturb tests beside it.
add_test(NAME bench.quick COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_quick_check ${CMAKE_SOURCE_DIR}
                                  ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(bench.quick PROPERTIES LABELS bench RUN_SERIAL ON TIMEOUT 120)
