# The cell's live view (docs/view.md): a Foxglove WebSocket server and its page, off the real-time path
# (Boost.Beast and nlohmann-json stay inside this library's sources).
add_library(cellguard_view STATIC
  view_frames.cpp
  view_people.cpp
  view_scene.cpp
  view_server.cpp
)
target_include_directories(cellguard_view PUBLIC "${CMAKE_SOURCE_DIR}")
target_link_libraries(cellguard_view
  PUBLIC cellguard_control cellguard_supervisor cellguard_cyclelog cellguard_simcell
  PRIVATE cellguard_flags Boost::system Threads::Threads nlohmann_json::nlohmann_json)
# An executable in the installed bindir serves the installed page; one in the build tree the source's.
target_compile_definitions(cellguard_view PRIVATE
  CELLGUARD_VIEW_SOURCE_PAGE="${CMAKE_CURRENT_SOURCE_DIR}/page"
  CELLGUARD_VIEW_INSTALLED_PAGE="${CMAKE_INSTALL_FULL_DATADIR}/cellguard/view"
  CELLGUARD_INSTALLED_BINDIR="${CMAKE_INSTALL_FULL_BINDIR}")
