# Configures tests/rt/platform with one CELLGUARD_RT case and checks the outcome.
#   cmake -DCASE=<missing_sdk|invalid_value|posix|fake_sdk> -DSOURCE_DIR=<repo> -DWORK_DIR=<dir>
#         [-DCMAKE_GENERATOR=<g> -DCMAKE_MAKE_PROGRAM=<path>] -P this
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(_project "${SOURCE_DIR}/tests/rt/platform")
set(_args -S "${_project}" -B "${WORK_DIR}" -DCELLGUARD_SOURCE_DIR=${SOURCE_DIR})
if(CMAKE_GENERATOR)
  list(APPEND _args -G "${CMAKE_GENERATOR}")
endif()
if(CMAKE_MAKE_PROGRAM)
  list(APPEND _args "-DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}")  # found even with the empty PATH below
endif()

if(CASE STREQUAL "missing_sdk")
  # An empty PATH too, so that an installed SDK does not make the case pass by accident.
  list(APPEND _args -DCELLGUARD_RT=xenomai "-DXENOMAI_ROOT_DIR=${WORK_DIR}/no-xenomai")
  set(_env ${CMAKE_COMMAND} -E env PATH=)
  set(_expect_failure TRUE)
  set(_expect "CELLGUARD_RT=xenomai: xeno-config was not found in ${WORK_DIR}/no-xenomai/bin"
              "-DXENOMAI_ROOT_DIR=<prefix>")
elseif(CASE STREQUAL "invalid_value")
  list(APPEND _args -DCELLGUARD_RT=rtai)
  set(_expect_failure TRUE)
  set(_expect "CELLGUARD_RT must be posix or xenomai, not 'rtai'")
elseif(CASE STREQUAL "posix")
  set(_expect_failure FALSE)
  set(_expect "platform: xenomai=OFF daq=comedi" "application link libraries: _libraries-NOTFOUND")
elseif(CASE STREQUAL "fake_sdk")
  list(APPEND _args -DCELLGUARD_RT=xenomai "-DXENOMAI_ROOT_DIR=${_project}/fake_xenomai")
  set(_expect_failure FALSE)
  set(_expect "platform: xenomai=ON daq=analogy"
              "platform compile options: -I/opt/fake-xenomai/include/cobalt;-D_GNU_SOURCE;-D__COBALT__"
              "application link libraries: -Wl,--wrap=main;-L/opt/fake-xenomai/lib;-lcobalt;-lpthread"
              "application link options: -Wl,-rpath,/opt/fake-xenomai/lib"
              # Only cellguardd is a Cobalt application: the library everything else links carries no
              # Cobalt link flags.
              "platform library link libraries: _platform_libraries-NOTFOUND")
else()
  message(FATAL_ERROR "unknown CASE '${CASE}'")
endif()

execute_process(COMMAND ${_env} "${CMAKE_COMMAND}" ${_args}
                RESULT_VARIABLE _result OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
set(_all "${_out}${_err}")
# CMake wraps long FATAL_ERROR messages over several indented lines: compare with whitespace collapsed.
string(REGEX REPLACE "[ \t\r\n]+" " " _flat "${_all}")
if(_expect_failure AND _result EQUAL 0)
  message(FATAL_ERROR "configuring succeeded but should have failed:\n${_all}")
endif()
if(NOT _expect_failure AND NOT _result EQUAL 0)
  message(FATAL_ERROR "configuring failed (${_result}):\n${_all}")
endif()
foreach(text IN LISTS _expect)
  string(FIND "${_flat}" "${text}" _at)
  if(_at EQUAL -1)
    message(FATAL_ERROR "expected '${text}' in the output:\n${_all}")
  endif()
endforeach()
message(STATUS "${CASE}: as expected")
