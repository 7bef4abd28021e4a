# `cellguard calibrate`: include() from tools/CMakeLists.txt and link cellguard_cli_calibrate into the command.
add_library(cellguard_cli_calibrate STATIC ${CMAKE_SOURCE_DIR}/tools/cli/calibrate_command.cpp
                                           ${CMAKE_SOURCE_DIR}/tools/cli/calibration_recording.cpp)
target_include_directories(cellguard_cli_calibrate PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(cellguard_cli_calibrate PUBLIC cellguard_sensing cellguard_supervisor CLI11::CLI11 PRIVATE cellguard_flags)
