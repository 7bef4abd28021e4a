#include "control/point_filters.hpp"

#include <algorithm>

namespace cellguard::control {

bool contains(const ConvexPolytope& polytope, const Vector3& point, double tolerance) {
  if (polytope.planes.empty()) return false;
  for (const Eigen::Vector4d& plane : polytope.planes) {
    if (plane.head<3>().dot(point) + plane[3] > tolerance) return false;
  }
  return true;
}

double distance_to_segment(const Vector3& point, const Vector3& a, const Vector3& b) {
  const Vector3 ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((point - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (point - (a + t * ab)).norm();
}

bool on_robot(const RobotModel& model, const KinematicsData& data, const Vector3& point, double margin) {
  for (const Capsule& capsule : model.capsules) {
    const Transform& frame = data.frame[capsule.frame];
    if (distance_to_segment(point, frame * capsule.a, frame * capsule.b) <= capsule.radius + margin)
      return true;
  }
  return false;
}

}  // namespace cellguard::control
