# The cycle log: its samples (the file format, docs/log-format.md), the writer used by the recorder and the
# reader used by export, plot and replay.
add_library(cellguard_cyclelog STATIC
  compressed_blocks.cpp
  cycle_record_fill.cpp
  log_codes.cpp
  log_reader.cpp
  log_writer.cpp)
target_include_directories(cellguard_cyclelog PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(cellguard_cyclelog PUBLIC cellguard_labcomm cellguard_control PRIVATE cellguard_flags PkgConfig::ZSTD)
