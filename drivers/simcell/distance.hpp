#pragma once
// Separation between solids, for the simulator's ground truth (true minimum distance between people and
// the robot). Distances are between surfaces and 0 when the solids touch or overlap.

#include "drivers/simcell/shapes.hpp"

namespace cellguard::simcell {

// Where two solids are nearest: a point of the first and a point of the second, the unit direction from
// the first towards the second (zero when it is not defined: the cores meet), and the distance that the
// matching *_distance function returns (bit for bit).
struct ClosestPoints {
  Vector3 on_first = Vector3::Zero();
  Vector3 on_second = Vector3::Zero();
  Vector3 direction = Vector3::Zero();
  double distance = 0.0;
};

// Shortest distance between segments p0-p1 and q0-q1 (closest points as in Ericson, Real-Time Collision
// Detection, 5.1.9).
double segment_segment_distance(const Vector3& p0, const Vector3& p1, const Vector3& q0,
                                const Vector3& q1) noexcept;
// The same with its closest points (on the segments).
ClosestPoints segment_segment_closest(const Vector3& p0, const Vector3& p1, const Vector3& q0,
                                      const Vector3& q1) noexcept;

double point_box_distance(const Vector3& point, const BoxShape& box) noexcept;
// The point of the box nearest to `point` (the point itself when it is inside).
Vector3 point_box_closest(const Vector3& point, const BoxShape& box) noexcept;

// Shortest distance between a segment and a box (0 when they intersect).
double segment_box_distance(const Vector3& p0, const Vector3& p1, const BoxShape& box) noexcept;
// The same with its closest points (on the segment, of the box).
ClosestPoints segment_box_closest(const Vector3& p0, const Vector3& p1, const BoxShape& box) noexcept;

double capsule_capsule_distance(const CapsuleShape& a, const CapsuleShape& b) noexcept;
double capsule_box_distance(const CapsuleShape& capsule, const BoxShape& box) noexcept;
// The same with closest points on the surfaces: each core's closest point moved by its radius along the
// direction between the cores (when the solids overlap the surface points pass each other; the direction
// still points from the first core to the second).
ClosestPoints capsule_capsule_closest(const CapsuleShape& a, const CapsuleShape& b) noexcept;
ClosestPoints capsule_box_closest(const CapsuleShape& capsule, const BoxShape& box) noexcept;

}  // namespace cellguard::simcell
