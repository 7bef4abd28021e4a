# `cellguard demo`: include() from tools/CMakeLists.txt and link cellguard_cli_demo into the command. It runs
# the daemon (cellguard_daemon), the simulated IRC5 and the plot in one process. Safe to include twice.
include(${CMAKE_SOURCE_DIR}/tools/cli/simulate_command.cmake)
include(${CMAKE_SOURCE_DIR}/tools/cli/plot_command.cmake)
include(${CMAKE_SOURCE_DIR}/tools/cli/sim_controller_command.cmake)
include(${CMAKE_SOURCE_DIR}/tools/safety/CMakeLists.txt)
if(NOT TARGET cellguard_cli_demo)
  add_library(cellguard_cli_demo STATIC ${CMAKE_SOURCE_DIR}/tools/cli/demo_command.cpp)
  target_include_directories(cellguard_cli_demo PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(cellguard_cli_demo PUBLIC CLI11::CLI11
                                           PRIVATE cellguard_daemon cellguard_simulation cellguard_sim_controller
                                                   cellguard_cli_plot cellguard_cli_export cellguard_cli_scenario cellguard_cyclelog cellguard_safety
                                                   cellguard_config spdlog::spdlog cellguard_flags)
endif()
