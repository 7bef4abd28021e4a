# Sharp GP2Y0A02YK0F conversion: calibration tables, filtering and classification of the spot readings.
add_library(cellguard_sensing STATIC
  calibration_table.cpp
  nominal_curve.cpp
  calibration_yaml.cpp
  calibration_pairs_csv.cpp
  calibration_fit.cpp
  reading.cpp
  spot_processor.cpp)
target_include_directories(cellguard_sensing PUBLIC ${CMAKE_SOURCE_DIR})
# yaml-cpp stays private: only calibration_yaml.cpp uses it, no header exposes it.
target_link_libraries(cellguard_sensing PRIVATE yaml-cpp cellguard_flags)
