# Sharp conversion: unit tests (one binary) and the per-scan benchmark.
cellguard_add_test(sensing_test
  SOURCES
    adc_test.cpp
    calibration_table_test.cpp
    calibration_yaml_test.cpp
    calibration_pairs_csv_test.cpp
    calibration_fit_test.cpp
    spot_processor_test.cpp
    no_allocation_test.cpp
  LIBS cellguard_sensing cellguard_test_allocation_counter)

if(CELLGUARD_BUILD_BENCHMARKS)
  add_executable(bench_sensing bench_sensing.cpp)
  target_link_libraries(bench_sensing PRIVATE cellguard_sensing cellguard_flags benchmark::benchmark
                                              benchmark::benchmark_main)
endif()
