# The process layer: configuration (yaml-cpp, strict validation, qhull for known obstacles), real-time
# set-up and hand-offs, supervisor, recorder and the cellguardd executable.
add_library(cellguard_config STATIC
  config/cell_config.cpp
  config/controller_config.cpp
  config/convex_hull.cpp
  config/daemon_config.cpp
  config/daq_wiring.cpp
  config/sensing_setup.cpp
  config/task_config.cpp
  config/yaml_reader.cpp
)
target_include_directories(cellguard_config PUBLIC "${CMAKE_SOURCE_DIR}")
target_link_libraries(cellguard_config PUBLIC cellguard_control cellguard_sensing yaml-cpp PRIVATE cellguard_flags PkgConfig::QHULL)
# An executable in the installed bindir reads the installed configuration; one in the build tree reads the
# source tree's (see default_config_path()).
target_compile_definitions(cellguard_config PRIVATE
  CELLGUARD_DEFAULT_CONFIG="${CMAKE_SOURCE_DIR}/config/cellguard.yaml"
  CELLGUARD_INSTALLED_BINDIR="${CMAKE_INSTALL_FULL_BINDIR}"
  CELLGUARD_INSTALLED_CONFIG="${CMAKE_INSTALL_FULL_SYSCONFDIR}/cellguard/cellguard.yaml")

foreach(part handoff rt supervisor plant view recorder runtime)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt" AND NOT part IN_LIST CELLGUARD_EXCLUDE_PARTS)
    add_subdirectory(${part})
  endif()
endforeach()
