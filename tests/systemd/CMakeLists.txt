# Tests of the systemd integration, the installation and the Debian package (shell scripts beside this
# file). They need systemd (systemd-analyze, systemd-sysusers, systemd-tmpfiles) and dpkg-dev, which
# tools/install-deps installs; a missing tool makes its test fail, never pass unseen.
find_program(CELLGUARD_SYSTEMD_ANALYZE systemd-analyze)
find_program(CELLGUARD_SYSTEMD_SYSUSERS systemd-sysusers)
find_program(CELLGUARD_DPKG_DEB dpkg-deb)
find_program(CELLGUARD_DPKG_SHLIBDEPS dpkg-shlibdeps)
find_program(CELLGUARD_BASH bash REQUIRED)

set(_here "${CMAKE_CURRENT_SOURCE_DIR}")
set(_work "${CMAKE_CURRENT_BINARY_DIR}")

# A test that fails at once, naming the missing tool.
function(cellguard_missing_tool_test name tool)
  add_test(NAME ${name} COMMAND "${CMAKE_COMMAND}" -E echo "${tool} not found: run tools/install-deps")
  set_tests_properties(${name} PROPERTIES WILL_FAIL ON)
endfunction()

# The daemon's executable, or until it exists a placeholder that only says so: verify needs a file to
# point ExecStart= at, and the rest of the unit is what the test is about.
if(TARGET cellguardd)
  set(_daemon "$<TARGET_FILE:cellguardd>")
  set(_with_daemon 1)
else()
  set(_daemon "${_work}/placeholder/cellguardd")
  file(WRITE "${_daemon}" "#!/bin/sh\necho 'cellguardd is not built yet (placeholder for systemd-analyze verify)' >&2\nexit 1\n")
  file(CHMOD "${_daemon}" PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                     WORLD_READ WORLD_EXECUTE)
  set(_with_daemon 0)
endif()

# The test copy of the unit: the same template, with the executables in a folder of the build tree.
function(cellguard_configure_test_unit output bindir)
  set(CMAKE_INSTALL_FULL_BINDIR "${bindir}")
  configure_file("${CMAKE_SOURCE_DIR}/systemd/cellguard.service.in" "${output}" @ONLY)
endfunction()
cellguard_configure_test_unit("${_work}/verify/cellguard.service" "${_work}/verify/bin")

if(CELLGUARD_SYSTEMD_ANALYZE)
  add_test(NAME systemd.verify_unit
           COMMAND "${CELLGUARD_BASH}" "${_here}/verify_unit.sh" "${CELLGUARD_SYSTEMD_ANALYZE}"
                   "${_work}/verify/cellguard.service" "${_work}/verify/bin" "$<TARGET_FILE:cellguard>" "${_daemon}")
  # The unit's exposure as systemd grades it (shown as 0.0-10.0; --threshold counts tenths). It scores 1.8
  # (18) with systemd 252; the threshold 2.0 catches hardening that is lost or weakened (dropping
  # ProtectSystem= and SystemCallFilter= gives 2.5).
  add_test(NAME systemd.security
           COMMAND "${CELLGUARD_SYSTEMD_ANALYZE}" security --offline=yes --threshold=20
                   "${_work}/verify/cellguard.service")
  set_tests_properties(systemd.security PROPERTIES ENVIRONMENT "SYSTEMD_LOG_LEVEL=warning")
else()
  cellguard_missing_tool_test(systemd.verify_unit systemd-analyze)
endif()

# What the score does not defend: real time, the board, the notify protocol (RestrictRealtime=yes would
# improve the score and break the daemon).
add_test(NAME systemd.unit_settings
         COMMAND "${CELLGUARD_BASH}" "${_here}/check_unit_settings.sh" "${CELLGUARD_SYSTEMD_OUT}/cellguard.service")

if(CELLGUARD_SYSTEMD_SYSUSERS)
  add_test(NAME systemd.sysusers_tmpfiles
           COMMAND "${CELLGUARD_BASH}" "${_here}/check_snippets.sh" "${CMAKE_SOURCE_DIR}/systemd/cellguard.sysusers.conf"
                   "${CMAKE_SOURCE_DIR}/systemd/cellguard.tmpfiles.conf" "${_work}/snippet-root")
else()
  cellguard_missing_tool_test(systemd.sysusers_tmpfiles systemd-sysusers)
endif()

# Installed locations, as Install.cmake computes them.
foreach(dir SYSTEMD_UNITDIR SYSUSERSDIR TMPFILESDIR UDEVRULESDIR)
  if(IS_ABSOLUTE "${CELLGUARD_${dir}}")
    set(_${dir} "${CELLGUARD_${dir}}")
  else()
    set(_${dir} "${CMAKE_INSTALL_PREFIX}/${CELLGUARD_${dir}}")
  endif()
endforeach()
set(_dirs "${CMAKE_INSTALL_FULL_BINDIR}" "${CELLGUARD_CONFIG_INSTALL_DIR}" "${_SYSTEMD_UNITDIR}" "${_SYSUSERSDIR}"
          "${_TMPFILESDIR}" "${_UDEVRULESDIR}")

add_test(NAME systemd.install
         COMMAND "${CELLGUARD_BASH}" "${_here}/check_install.sh" "${CMAKE_COMMAND}" "${CMAKE_BINARY_DIR}"
                 "${_work}/install-root" ${_dirs} "${CMAKE_INSTALL_FULL_DOCDIR}" ${_with_daemon})

if(CELLGUARD_DPKG_DEB AND CELLGUARD_DPKG_SHLIBDEPS)
  add_test(NAME systemd.package
           COMMAND "${CELLGUARD_BASH}" "${_here}/check_package.sh" "${CMAKE_CPACK_COMMAND}"
                   "${CMAKE_BINARY_DIR}/CPackConfig.cmake" "${_work}/package" ${_dirs} ${_with_daemon})
else()
  cellguard_missing_tool_test(systemd.package "dpkg-deb or dpkg-shlibdeps (dpkg-dev)")
endif()
set_tests_properties(systemd.package PROPERTIES LABELS package TIMEOUT 300)
