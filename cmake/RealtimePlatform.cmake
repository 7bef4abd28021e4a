# The real-time platform of the daemon: CELLGUARD_RT=posix (default: plain POSIX, PREEMPT_RT or a normal
# kernel) or xenomai (Xenomai 3 Cobalt through its POSIX skin).
#
# Provides
#   cellguard_rt_platform   INTERFACE target carrying the platform's compile flags; the daemon's targets
#                           get them by linking cellguard_rt (which links this target PUBLIC).
#   cellguard_rt_application
#                           INTERFACE target carrying the platform's link flags, for the executables that
#                           run the daemon's real-time threads as a real-time process: cellguardd only.
#                           With xenomai it makes the executable a Cobalt application (it then needs a
#                           Cobalt kernel to start); with posix it is empty.
#   CELLGUARD_RT_XENOMAI    ON with xenomai (also the compile definition CELLGUARD_RT_XENOMAI=1).
#   CELLGUARD_DAQ_API       "comedi" or "analogy": with Xenomai, Analogy (its RTDM DAQ framework) replaces
#                           Comedi, so the DAQ part reads this variable to choose its backend. Include this
#                           file before the drivers are added for the variable to be set there.
#
# With xenomai, xeno-config is looked up in XENOMAI_ROOT_DIR/bin (default /usr/xenomai) and its
# `--skin=posix --cflags` / `--ldflags` output is applied. The ldflags wrap the POSIX calls (pthread_*,
# sem_*, clock_*, send/recv, read/ioctl) onto Cobalt and wrap main() to initialise the Cobalt library,
# which stops the process when the kernel has no Cobalt core. That is why only cellguardd gets them: the
# `cellguard` tools (simulate, replay, placement, the in-process demo) and the tests of a Xenomai build
# stay plain Linux programs that run on the build machine; the code compiled with the Cobalt headers but
# linked without libcobalt finds no Cobalt services (rt::mode_switches_counted() is false there).
include_guard(GLOBAL)

set(CELLGUARD_RT "posix" CACHE STRING "Real-time platform of the daemon: posix or xenomai")
set_property(CACHE CELLGUARD_RT PROPERTY STRINGS posix xenomai)
set(XENOMAI_ROOT_DIR "/usr/xenomai" CACHE PATH "Xenomai installation prefix (holds bin/xeno-config)")

if(NOT TARGET cellguard_rt_platform)
  add_library(cellguard_rt_platform INTERFACE)
  add_library(cellguard_rt_application INTERFACE)
endif()

if(CELLGUARD_RT STREQUAL "posix")
  set(CELLGUARD_RT_XENOMAI OFF)
  set(CELLGUARD_DAQ_API "comedi")
elseif(CELLGUARD_RT STREQUAL "xenomai")
  find_program(XENO_CONFIG xeno-config HINTS "${XENOMAI_ROOT_DIR}/bin" "${XENOMAI_ROOT_DIR}"
               NO_CACHE NO_DEFAULT_PATH)
  if(NOT XENO_CONFIG)
    find_program(XENO_CONFIG xeno-config NO_CACHE)
  endif()
  if(NOT XENO_CONFIG)
    message(FATAL_ERROR
      "CELLGUARD_RT=xenomai: xeno-config was not found in ${XENOMAI_ROOT_DIR}/bin nor on PATH. Install the "
      "Xenomai 3 SDK (libcobalt and xeno-config) and point at it with -DXENOMAI_ROOT_DIR=<prefix> (the "
      "directory that holds bin/xeno-config), or configure with -DCELLGUARD_RT=posix.")
  endif()
  foreach(kind cflags ldflags libdir)
    execute_process(COMMAND "${XENO_CONFIG}" --skin=posix --${kind}
                    OUTPUT_VARIABLE _xeno_${kind} ERROR_VARIABLE _xeno_error RESULT_VARIABLE _xeno_result
                    OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(NOT _xeno_result EQUAL 0)
      message(FATAL_ERROR
        "CELLGUARD_RT=xenomai: `${XENO_CONFIG} --skin=posix --${kind}` failed (${_xeno_result}): ${_xeno_error}")
    endif()
    separate_arguments(_xeno_${kind} UNIX_COMMAND "${_xeno_${kind}}")
  endforeach()
  target_compile_options(cellguard_rt_platform INTERFACE ${_xeno_cflags})
  # Link flags go with the libraries so that the wrappers and -lcobalt come after the objects.
  target_link_libraries(cellguard_rt_application INTERFACE ${_xeno_ldflags})
  # xeno-config gives -L but no run path: without one the loader finds libcobalt only when the SDK's lib
  # folder is in ld.so.conf. The run path names the SDK's prefix, which the target shares with the build.
  target_link_options(cellguard_rt_application INTERFACE "-Wl,-rpath,${_xeno_libdir}")
  target_compile_definitions(cellguard_rt_platform INTERFACE CELLGUARD_RT_XENOMAI=1)
  set(CELLGUARD_RT_XENOMAI ON)
  set(CELLGUARD_DAQ_API "analogy")
  message(STATUS "Real-time platform: Xenomai (${XENO_CONFIG})")
else()
  message(FATAL_ERROR "CELLGUARD_RT must be posix or xenomai, not '${CELLGUARD_RT}'")
endif()
