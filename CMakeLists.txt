cmake_minimum_required(VERSION 3.25)
project(cellguard VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CELLGUARD_WERROR "Treat warnings as errors" ON)
option(CELLGUARD_BUILD_TESTS "Build the unit and integration tests" ON)
option(CELLGUARD_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
set(CELLGUARD_EXCLUDE_PARTS "" CACHE STRING "Driver parts (e.g. daq;simcell) to leave out of the build")
option(CELLGUARD_FUZZ "Build the libFuzzer targets (clang only)" OFF)
# address: AddressSanitizer + UndefinedBehaviorSanitizer (preset asan); thread: ThreadSanitizer (preset tsan).
set(CELLGUARD_SANITIZE "" CACHE STRING "Sanitizers of the build: empty, address or thread")
set_property(CACHE CELLGUARD_SANITIZE PROPERTY STRINGS "" address thread)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # Paths relative to the source tree and the working directory left out of the hash: a clone elsewhere (a
  # CI checkout, a second worktree) hits the objects of this one.
  set(CELLGUARD_CCACHE ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR} CCACHE_NOHASHDIR=true
                       ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CELLGUARD_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CELLGUARD_CCACHE})
endif()

# Every executable lands in <build>/bin.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")

include(GNUInstallDirs)
include(cmake/CompilerFlags.cmake)
include(cmake/Dependencies.cmake)
include(cmake/BuildInfo.cmake)

add_subdirectory(control)
include(cmake/RealtimePlatform.cmake)
add_subdirectory(drivers)
add_subdirectory(daemon)
add_subdirectory(tools)

# Installation and the Debian package; after the targets so that the rules see which executables exist.
include(cmake/Install.cmake)
include(cmake/Packaging.cmake)

if(CELLGUARD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
