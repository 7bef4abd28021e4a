# `cellguard simulate`: include() from tools/CMakeLists.txt and link cellguard_cli_simulate into the command.
# Also brings the closed-loop simulation library (tools/simulation/). Safe to include twice.
include(${CMAKE_SOURCE_DIR}/tools/sim_controller/CMakeLists.txt)
include(${CMAKE_SOURCE_DIR}/tools/simulation/CMakeLists.txt)
include(${CMAKE_SOURCE_DIR}/tools/safety/CMakeLists.txt)
if(NOT TARGET cellguard_cli_simulate)
  add_library(cellguard_cli_simulate STATIC ${CMAKE_SOURCE_DIR}/tools/cli/simulate_command.cpp)
  target_include_directories(cellguard_cli_simulate PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(cellguard_cli_simulate PUBLIC cellguard_simulation cellguard_runtime cellguard_cyclelog cellguard_safety
                                               CLI11::CLI11 PRIVATE cellguard_flags)
endif()
