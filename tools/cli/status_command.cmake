# `cellguard status`: include() from tools/CMakeLists.txt and link cellguard_cli_status into the command.
add_library(cellguard_cli_status STATIC ${CMAKE_SOURCE_DIR}/tools/cli/status_command.cpp)
target_include_directories(cellguard_cli_status PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(cellguard_cli_status PUBLIC cellguard_supervisor CLI11::CLI11 PRIVATE cellguard_flags)
