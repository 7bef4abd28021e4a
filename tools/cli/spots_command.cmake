# `cellguard spots`: include() from tools/CMakeLists.txt and link cellguard_cli_spots into the command.
add_library(cellguard_cli_spots STATIC ${CMAKE_SOURCE_DIR}/tools/cli/spots_command.cpp)
target_include_directories(cellguard_cli_spots PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(cellguard_cli_spots PUBLIC cellguard_supervisor CLI11::CLI11 PRIVATE cellguard_flags)
