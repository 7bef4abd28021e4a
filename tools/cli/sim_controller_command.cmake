# `cellguard sim-controller`: include() from tools/CMakeLists.txt and link cellguard_cli_sim_controller into
# the command. Also brings the simulated controller library (tools/sim_controller/). Safe to include twice.
include(${CMAKE_SOURCE_DIR}/tools/sim_controller/CMakeLists.txt)
if(NOT TARGET cellguard_cli_sim_controller)
  add_library(cellguard_cli_sim_controller STATIC ${CMAKE_SOURCE_DIR}/tools/cli/sim_controller_command.cpp)
  target_include_directories(cellguard_cli_sim_controller PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(cellguard_cli_sim_controller PUBLIC cellguard_sim_controller CLI11::CLI11
                                                     PRIVATE cellguard_flags)
endif()
