#pragma once

#include <string>
#include <vector>

#include "control/kinematics.hpp"
#include "control/robot_model.hpp"

// Filters for detected points that are not people: points on known obstacles (convex hulls of the cell's
// fixtures) and points on the robot itself (self-detection).
namespace cellguard::control {

// A convex polytope as an intersection of half-spaces n.x + offset <= 0 (n unit, pointing outwards).
// Built from vertex lists by the configuration layer (qhull); here only evaluated.
struct ConvexPolytope {
  std::string name;
  std::vector<Eigen::Vector4d> planes;  // (n_x, n_y, n_z, offset)
};

// True when the point lies inside or within `tolerance` of the polytope.
bool contains(const ConvexPolytope& polytope, const Vector3& point, double tolerance = 0.0);

// Distance from a point to a segment.
double distance_to_segment(const Vector3& point, const Vector3& a, const Vector3& b);

// True when the point lies within `margin` of any collision capsule of the robot at the state in `data`.
bool on_robot(const RobotModel& model, const KinematicsData& data, const Vector3& point, double margin);

}  // namespace cellguard::control
