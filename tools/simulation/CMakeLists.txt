# The closed-loop simulation of the whole cell (scene, sensors, sensing chain, controller, servo model),
# used by `cellguard simulate`, the acceptance tests and the benchmarks.
if(NOT TARGET cellguard_simulation)
  add_library(cellguard_simulation STATIC ${CMAKE_CURRENT_LIST_DIR}/closed_loop.cpp
                                          ${CMAKE_CURRENT_LIST_DIR}/run_summary.cpp
                                          ${CMAKE_CURRENT_LIST_DIR}/start_pose.cpp)
  target_include_directories(cellguard_simulation PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(cellguard_simulation PUBLIC cellguard_config cellguard_simcell cellguard_sensing
                                                    cellguard_sim_controller PRIVATE cellguard_flags)
endif()
