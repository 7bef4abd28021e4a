# Hardware and wire: each part is its own library under drivers/<part>/.
foreach(part labcomm sensing daq simcell simdaq orca egm udp cyclelog)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt" AND NOT part IN_LIST CELLGUARD_EXCLUDE_PARTS)
    add_subdirectory(${part})
  endif()
endforeach()
