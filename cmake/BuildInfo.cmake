# Records how this build was made (compiler, flags, commit) so that logs can name the build that wrote them.
find_package(Git QUIET)
set(CELLGUARD_GIT_COMMIT "unknown")
if(GIT_FOUND)
  execute_process(COMMAND "${GIT_EXECUTABLE}" rev-parse --short=12 HEAD
                  WORKING_DIRECTORY "${CMAKE_SOURCE_DIR}" OUTPUT_VARIABLE _commit
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _rc)
  if(_rc EQUAL 0)
    set(CELLGUARD_GIT_COMMIT "${_commit}")
  endif()
endif()
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
set(CELLGUARD_CXX_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_bt}} ${CELLGUARD_FP_FLAGS}")
string(STRIP "${CELLGUARD_CXX_FLAGS}" CELLGUARD_CXX_FLAGS)
configure_file("${CMAKE_SOURCE_DIR}/cmake/build_info.cpp.in" "${CMAKE_BINARY_DIR}/generated/build_info.cpp" @ONLY)
