# `cellguard replay`: include() from tools/CMakeLists.txt and link cellguard_cli_replay into the command.
include(${CMAKE_SOURCE_DIR}/tools/replay/CMakeLists.txt)
include(${CMAKE_SOURCE_DIR}/tools/cli/export_command.cmake)
include(${CMAKE_SOURCE_DIR}/tools/cli/judge_command.cmake)
if(NOT TARGET cellguard_cli_replay)
  add_library(cellguard_cli_replay STATIC ${CMAKE_SOURCE_DIR}/tools/cli/replay_command.cpp)
  target_include_directories(cellguard_cli_replay PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(cellguard_cli_replay PUBLIC cellguard_replay cellguard_cli_export cellguard_cli_judge cellguard_safety cellguard_config
                                             cellguard_cyclelog CLI11::CLI11 nlohmann_json::nlohmann_json
                                             PRIVATE cellguard_flags)
endif()
