# The `cellguard` command and its subcommands.
include(cli/calibrate_command.cmake)
include(cli/sim_controller_command.cmake)
include(cli/status_command.cmake)
include(cli/spots_command.cmake)
include(cli/reload_command.cmake)
include(cli/simulate_command.cmake)
include(cli/export_command.cmake)
include(cli/plot_command.cmake)
include(cli/demo_command.cmake)
include(cli/replay_command.cmake)
include(cli/judge_command.cmake)
include(cli/placement_command.cmake)
include(cli/view_command.cmake)

add_library(cellguard_cli STATIC
  cli/arguments.cpp
  cli/model_commands.cpp
)
target_include_directories(cellguard_cli PUBLIC "${CMAKE_SOURCE_DIR}")
target_link_libraries(cellguard_cli PUBLIC cellguard_config cellguard_control CLI11::CLI11 nlohmann_json::nlohmann_json
                                    PRIVATE cellguard_flags)

add_executable(cellguard cellguard.cpp)
target_link_libraries(cellguard PRIVATE cellguard_cli cellguard_cli_calibrate cellguard_cli_sim_controller
                                cellguard_cli_simulate cellguard_cli_status cellguard_cli_spots cellguard_cli_reload
                                cellguard_cli_export cellguard_cli_plot cellguard_cli_demo cellguard_cli_replay
                                cellguard_cli_judge cellguard_cli_view
                                cellguard_cli_placement
                                cellguard_flags)
