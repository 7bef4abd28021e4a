# `cellguard export`: include() from tools/CMakeLists.txt and link cellguard_cli_export into the command.
# Safe to include twice (plot_command.cmake includes it too).
if(NOT TARGET cellguard_cli_export)
  add_library(cellguard_cli_export STATIC ${CMAKE_SOURCE_DIR}/tools/cli/export_command.cpp)
  target_include_directories(cellguard_cli_export PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(cellguard_cli_export PUBLIC cellguard_cyclelog CLI11::CLI11 PRIVATE cellguard_flags)
endif()
