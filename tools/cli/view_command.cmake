# `cellguard view`: include() from tools/CMakeLists.txt and link cellguard_cli_view into the command.
if(NOT TARGET cellguard_cli_view)
  add_library(cellguard_cli_view STATIC ${CMAKE_SOURCE_DIR}/tools/cli/view_command.cpp)
  target_include_directories(cellguard_cli_view PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(cellguard_cli_view PUBLIC CLI11::CLI11
                                           PRIVATE cellguard_view cellguard_cyclelog cellguard_config cellguard_flags)
endif()
