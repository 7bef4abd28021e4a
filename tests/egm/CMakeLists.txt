# ABB EGM link: schema on the wire, codec, session state machine, no allocation.
# The tests build EgmRobot datagrams with the generated code, so they link the schema library too.
cellguard_add_test(egm_test
  SOURCES schema_test.cpp codec_test.cpp session_test.cpp no_allocation_test.cpp
  LIBS cellguard_egm cellguard_egm_proto cellguard_test_allocation_counter)

# libFuzzer target for the EgmRobot decoder (CELLGUARD_FUZZ=ON with clang).
cellguard_add_fuzzer(fuzz_egm_decoder SOURCES fuzz_egm_decoder.cpp INSTRUMENT cellguard_egm
                     LIBS cellguard_orca cellguard_egm_proto)
