# A project with nothing but the platform module, configured by check_platform.cmake (no compiler needed).
cmake_minimum_required(VERSION 3.25)
project(cellguard_platform_check LANGUAGES NONE)
include("${CELLGUARD_SOURCE_DIR}/cmake/RealtimePlatform.cmake")
get_target_property(_options cellguard_rt_platform INTERFACE_COMPILE_OPTIONS)
get_target_property(_libraries cellguard_rt_platform INTERFACE_LINK_LIBRARIES)
message(STATUS "platform: xenomai=${CELLGUARD_RT_XENOMAI} daq=${CELLGUARD_DAQ_API}")
message(STATUS "platform compile options: ${_options}")
message(STATUS "platform link libraries: ${_libraries}")
