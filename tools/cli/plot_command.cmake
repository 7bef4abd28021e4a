# `cellguard plot`: include() from tools/CMakeLists.txt and link cellguard_cli_plot into the command. It runs
# gnuplot (Debian package gnuplot-nox) at run time.
include(${CMAKE_SOURCE_DIR}/tools/cli/export_command.cmake)
if(NOT TARGET cellguard_cli_plot)
  add_library(cellguard_cli_plot STATIC ${CMAKE_SOURCE_DIR}/tools/cli/plot_command.cpp)
  target_include_directories(cellguard_cli_plot PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(cellguard_cli_plot PUBLIC cellguard_cli_export cellguard_cyclelog CLI11::CLI11
                                           PRIVATE yaml-cpp cellguard_flags)
endif()
