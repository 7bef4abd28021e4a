# LabComm2014 encoder and decoder (standard library only).
add_library(cellguard_labcomm STATIC
  decoder.cpp
  encoder.cpp
  error.cpp
  packet.cpp
  sample_table.cpp
  signature.cpp
  stream_reader.cpp)
target_include_directories(cellguard_labcomm PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_features(cellguard_labcomm PUBLIC cxx_std_20)
target_link_libraries(cellguard_labcomm PRIVATE cellguard_flags)
