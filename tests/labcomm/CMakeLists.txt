# LabComm2014 codec tests.
cellguard_add_test(labcomm_test
  SOURCES wire_test.cpp value_codec_test.cpp stream_test.cpp
  LIBS cellguard_labcomm cellguard_orca)

# Separate binary: it replaces the global allocation functions to count heap allocations.
cellguard_add_test(labcomm_no_allocation_test
  SOURCES no_allocation_test.cpp
  LIBS cellguard_labcomm cellguard_orca cellguard_test_allocation_counter)

if(CELLGUARD_BUILD_BENCHMARKS)
  add_executable(bench_labcomm bench_labcomm.cpp)
  target_link_libraries(bench_labcomm PRIVATE cellguard_labcomm cellguard_orca cellguard_flags benchmark::benchmark)
endif()

# libFuzzer target for the decoder (CELLGUARD_FUZZ=ON with clang).
cellguard_add_fuzzer(fuzz_labcomm_decoder SOURCES fuzz_labcomm_decoder.cpp INSTRUMENT cellguard_labcomm)
