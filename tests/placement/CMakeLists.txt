include(${CMAKE_SOURCE_DIR}/tools/placement/CMakeLists.txt)

cellguard_add_test(placement_test
  SOURCES placement_test.cpp
  LIBS cellguard_placement cellguard_config)
target_include_directories(placement_test PRIVATE ${CMAKE_SOURCE_DIR})

cellguard_add_test(placement_command_test
  SOURCES placement_command_test.cpp
  LIBS nlohmann_json::nlohmann_json)
target_include_directories(placement_command_test PRIVATE ${CMAKE_SOURCE_DIR})
add_dependencies(placement_command_test cellguard)

cellguard_add_test(placement_plan_test
  SOURCES plan_test.cpp
  LIBS cellguard_placement)
target_include_directories(placement_plan_test PRIVATE ${CMAKE_SOURCE_DIR})
