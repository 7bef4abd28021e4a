# `cellguard placement`: include() from tools/CMakeLists.txt and link cellguard_cli_placement into the
# command. --curve runs gnuplot (Debian package gnuplot-nox) at run time.
include(${CMAKE_SOURCE_DIR}/tools/placement/CMakeLists.txt)
include(${CMAKE_SOURCE_DIR}/tools/simulation/CMakeLists.txt)
if(NOT TARGET cellguard_cli_placement)
  add_library(cellguard_cli_placement STATIC ${CMAKE_SOURCE_DIR}/tools/cli/placement_command.cpp)
  target_include_directories(cellguard_cli_placement PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(cellguard_cli_placement PUBLIC cellguard_placement cellguard_config cellguard_simulation CLI11::CLI11
                                                PRIVATE nlohmann_json::nlohmann_json cellguard_flags)
endif()
