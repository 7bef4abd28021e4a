# `cellguard judge`: include() from tools/CMakeLists.txt and link cellguard_cli_judge into the command.
# Safe to include twice (replay_command.cmake includes it too).
include(${CMAKE_SOURCE_DIR}/tools/safety/CMakeLists.txt)
if(NOT TARGET cellguard_cli_judge)
  add_library(cellguard_cli_judge STATIC ${CMAKE_SOURCE_DIR}/tools/cli/judge_command.cpp)
  target_include_directories(cellguard_cli_judge PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(cellguard_cli_judge PUBLIC cellguard_safety cellguard_cyclelog cellguard_config CLI11::CLI11
                                            nlohmann_json::nlohmann_json PRIVATE cellguard_flags)
endif()
