# Simulated cell: unit tests (one binary; no_allocation_test.cpp replaces operator new for all of it) and
# the ray-casting benchmark.
cellguard_add_test(simcell_test
  SOURCES
    random_test.cpp
    ray_cast_test.cpp
    distance_test.cpp
    person_model_test.cpp
    waypoint_path_test.cpp
    scenario_yaml_test.cpp
    sensor_model_test.cpp
    simulated_cell_test.cpp
    simulated_cell_truth_test.cpp
    scenario_files_test.cpp
    no_allocation_test.cpp
  LIBS cellguard_simcell cellguard_config cellguard_test_allocation_counter)

if(CELLGUARD_BUILD_BENCHMARKS)
  add_executable(bench_simcell bench_simcell.cpp)
  target_link_libraries(bench_simcell PRIVATE cellguard_simcell cellguard_config cellguard_flags
                                              benchmark::benchmark benchmark::benchmark_main)
  target_compile_definitions(bench_simcell PRIVATE CELLGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
