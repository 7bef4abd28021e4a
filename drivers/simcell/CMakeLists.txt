# The simulated cell: people, objects and the robot as convex solids, ray casting of the spots, and a model
# of the Sharp sensors and the DAQ that produces the counts a real board would.
add_library(cellguard_simcell STATIC
  distance.cpp
  person_model.cpp
  person_track.cpp
  ray_cast.cpp
  scenario.cpp
  scenario_yaml.cpp
  shapes.cpp
  sharp_curve.cpp
  simulated_cell.cpp
  spot_sensor.cpp
  waypoint_path.cpp)
target_include_directories(cellguard_simcell PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(cellguard_simcell PUBLIC cellguard_control PRIVATE yaml-cpp cellguard_flags)
