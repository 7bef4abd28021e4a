# Hardware and wire: each part is its own library under drivers/<part>/.
foreach(part labcomm sensing daq simcell)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()
