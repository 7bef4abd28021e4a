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

# libFuzzer target for the decoder: needs clang, so it is opt-in.
option(CELLGUARD_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(CELLGUARD_FUZZ)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    # The library sources are compiled into the target so that they carry the coverage instrumentation.
    get_target_property(_labcomm_dir cellguard_labcomm SOURCE_DIR)
    get_target_property(_labcomm_sources cellguard_labcomm SOURCES)
    list(TRANSFORM _labcomm_sources PREPEND "${_labcomm_dir}/")
    add_executable(fuzz_labcomm_decoder fuzz_labcomm_decoder.cpp ${_labcomm_sources})
    target_include_directories(fuzz_labcomm_decoder PRIVATE ${CMAKE_SOURCE_DIR})
    target_link_libraries(fuzz_labcomm_decoder PRIVATE cellguard_flags)
    set(_fuzz_sanitizers "fuzzer")
    if(NOT CELLGUARD_SANITIZE)
      string(APPEND _fuzz_sanitizers ",address,undefined")
    endif()
    target_compile_options(fuzz_labcomm_decoder PRIVATE -fsanitize=${_fuzz_sanitizers} -fno-omit-frame-pointer)
    target_link_options(fuzz_labcomm_decoder PRIVATE -fsanitize=${_fuzz_sanitizers})
  else()
    message(WARNING "CELLGUARD_FUZZ needs clang; fuzz_labcomm_decoder is not built")
  endif()
endif()
