# Installation (GNUInstallDirs): the executables, the configuration in <sysconfdir>/cellguard with the
# layout of config/ (cellguard.yaml names its robot, spot and calibration files relative to itself), the
# systemd unit, the sysusers and tmpfiles snippets, the udev rule of the DAQ board and the documentation.
# The unit and the binaries refer to the configured prefix (CMAKE_INSTALL_FULL_*), so a package must be
# built from a tree configured with the prefix it installs to (-DCMAKE_INSTALL_PREFIX=/usr for the .deb).

# systemd and udev look in <prefix>/lib/..., not in the multiarch CMAKE_INSTALL_LIBDIR.
set(CELLGUARD_SYSTEMD_UNITDIR "lib/systemd/system" CACHE STRING "systemd unit folder (relative to the prefix)")
set(CELLGUARD_SYSUSERSDIR "lib/sysusers.d" CACHE STRING "sysusers.d folder (relative to the prefix)")
set(CELLGUARD_TMPFILESDIR "lib/tmpfiles.d" CACHE STRING "tmpfiles.d folder (relative to the prefix)")
set(CELLGUARD_UDEVRULESDIR "lib/udev/rules.d" CACHE STRING "udev rules folder (relative to the prefix)")
set(CELLGUARD_CONFIG_INSTALL_DIR "${CMAKE_INSTALL_FULL_SYSCONFDIR}/cellguard")

install(TARGETS cellguard RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
# The daemon's executable arrives later; until then the rest installs without it.
if(TARGET cellguardd)
  install(TARGETS cellguardd RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
endif()

# The configuration files, listed once for the install rule and for the package's conffiles.
set(CELLGUARD_CONFIG_PATTERNS *.yaml *.urdf *.csv)
list(TRANSFORM CELLGUARD_CONFIG_PATTERNS PREPEND "${CMAKE_SOURCE_DIR}/config/" OUTPUT_VARIABLE _globs)
file(GLOB_RECURSE CELLGUARD_CONFIG_FILES RELATIVE "${CMAKE_SOURCE_DIR}/config" CONFIGURE_DEPENDS ${_globs})
list(SORT CELLGUARD_CONFIG_FILES)
foreach(file IN LISTS CELLGUARD_CONFIG_FILES)
  get_filename_component(_subdir "${file}" DIRECTORY)
  install(FILES "config/${file}" DESTINATION "${CELLGUARD_CONFIG_INSTALL_DIR}/${_subdir}"
          PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
endforeach()

# Units and snippets, configured with the installed paths.
set(CELLGUARD_SYSTEMD_OUT "${CMAKE_BINARY_DIR}/systemd")
configure_file("${CMAKE_SOURCE_DIR}/systemd/cellguard.service.in" "${CELLGUARD_SYSTEMD_OUT}/cellguard.service" @ONLY)
install(FILES "${CELLGUARD_SYSTEMD_OUT}/cellguard.service" DESTINATION "${CELLGUARD_SYSTEMD_UNITDIR}")
install(FILES systemd/cellguard.sysusers.conf DESTINATION "${CELLGUARD_SYSUSERSDIR}" RENAME cellguard.conf)
install(FILES systemd/cellguard.tmpfiles.conf DESTINATION "${CELLGUARD_TMPFILESDIR}" RENAME cellguard.conf)
install(FILES systemd/91-cellguard-comedi.rules DESTINATION "${CELLGUARD_UDEVRULESDIR}")

# The live view's page (docs/view.md); three.js comes from Debian's libjs-three.
install(FILES daemon/view/page/index.html DESTINATION "${CMAKE_INSTALL_DATADIR}/cellguard/view")

install(FILES README.md DESTINATION "${CMAKE_INSTALL_DOCDIR}")
install(FILES systemd/README.md DESTINATION "${CMAKE_INSTALL_DOCDIR}" RENAME README.systemd.md)
install(DIRECTORY docs/ DESTINATION "${CMAKE_INSTALL_DOCDIR}" FILES_MATCHING PATTERN "*.md")
