# The math layer: pure, deterministic, allocation-free after set-up. Depends on Eigen and urdfdom only.
add_library(cellguard_control STATIC
  beam_model.cpp
  contact_limits.cpp
  cycle.cpp
  damped_pseudoinverse.cpp
  danger_field.cpp
  detection.cpp
  evasion.cpp
  gauss_legendre.cpp
  kinematics.cpp
  point_filters.cpp
  presence_limit.cpp
  prioritized_clik.cpp
  ray_cast.cpp
  reference_limiter.cpp
  robot_model.cpp
  safety_controller.cpp
  task_release.cpp
  task_trajectory.cpp
  wire_model.cpp
  "${CMAKE_BINARY_DIR}/generated/build_info.cpp"
)
target_include_directories(cellguard_control PUBLIC "${CMAKE_SOURCE_DIR}")
target_link_libraries(cellguard_control PUBLIC Eigen3::Eigen PRIVATE cellguard_flags PkgConfig::URDFDOM)
