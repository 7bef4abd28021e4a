# The Debian package (cpack -G DEB, or `cmake --build <build> --target package`). Build it from a tree
# configured with -DCMAKE_INSTALL_PREFIX=/usr: the package installs to the configured prefix, because the
# unit and the executables name the installed paths (see Install.cmake).
set(CELLGUARD_PACKAGE_MAINTAINER "cellguard maintainers <cellguard@localhost>"
    CACHE STRING "Maintainer field of the Debian package")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME cellguard)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_CONTACT "${CELLGUARD_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "safety control of a robot cell with a distributed distance sensor")
set(CPACK_PACKAGE_DESCRIPTION
    "cellguard reads about twenty infrared distance sensors on an ABB IRB 140 through a Comedi DAQ board, "
    "evaluates the kinetostatic danger field at the detected points and modifies the joint references sent "
    "at 250 Hz to the IRC5 controller so that the robot evades a person while keeping its task where it "
    "can. It is a complementary safety layer, not a certified safety function. The package holds the "
    "daemon cellguardd, the cellguard command, the configuration in /etc/cellguard and a hardened systemd "
    "unit running the daemon with real-time priorities as the user cellguard.")
set(CPACK_PACKAGING_INSTALL_PREFIX "${CMAKE_INSTALL_PREFIX}")
set(CPACK_STRIP_FILES ON)  # debug information stays in the build tree

set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${CELLGUARD_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# Library dependencies come from dpkg-shlibdeps (dpkg-dev), e.g. libcomedi0, which also creates the group
# iocard; the unit and the snippets want systemd.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "systemd, libjs-three")

# The configuration in /etc is the administrator's: dpkg keeps local changes on upgrade (conffiles).
set(_conffiles "")
foreach(file IN LISTS CELLGUARD_CONFIG_FILES)
  string(APPEND _conffiles "${CELLGUARD_CONFIG_INSTALL_DIR}/${file}\n")
endforeach()
file(WRITE "${CMAKE_BINARY_DIR}/debian/conffiles" "${_conffiles}")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    "${CMAKE_SOURCE_DIR}/cmake/debian/postinst" "${CMAKE_SOURCE_DIR}/cmake/debian/prerm"
    "${CMAKE_SOURCE_DIR}/cmake/debian/postrm" "${CMAKE_BINARY_DIR}/debian/conffiles")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)

include(CPack)
