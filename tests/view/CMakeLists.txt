# The live view (docs/view.md) against independent clients: python3-websockets speaks the Foxglove
# WebSocket protocol to `cellguard view`, headless Chromium loads the page (tools/install-deps installs
# both, and libjs-three).
# Debian's interpreter, which sees the Debian packages python3-websockets and python3-yaml.
find_program(CELLGUARD_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT CELLGUARD_DEBIAN_PYTHON)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  set(CELLGUARD_DEBIAN_PYTHON ${CELLGUARD_DEBIAN_PYTHON})
endif()
add_test(NAME view_protocol
         COMMAND ${CELLGUARD_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/view_protocol_test.py
                 $<TARGET_FILE:cellguard> ${CMAKE_SOURCE_DIR}/config ${CMAKE_CURRENT_BINARY_DIR}/protocol)
set_tests_properties(view_protocol PROPERTIES TIMEOUT 120)
add_test(NAME view_page
         COMMAND ${CELLGUARD_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/view_page_test.py
                 $<TARGET_FILE:cellguard> ${CMAKE_SOURCE_DIR}/config ${CMAKE_CURRENT_BINARY_DIR}/page)
set_tests_properties(view_page PROPERTIES TIMEOUT 120)
# The daemon's own view in `cellguard demo` (real-time threads: with the timing tests, one at a time).
add_test(NAME view_demo
         COMMAND ${CELLGUARD_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/view_demo_test.py
                 $<TARGET_FILE:cellguard> ${CMAKE_CURRENT_BINARY_DIR}/demo)
set_tests_properties(view_demo PROPERTIES LABELS timing RUN_SERIAL TRUE TIMEOUT 60)
cellguard_add_test(view_scene_test
  SOURCES view_scene_test.cpp
  LIBS cellguard_view cellguard_config nlohmann_json::nlohmann_json)
