#pragma once
// Separation between solids, for the simulator's ground truth (true minimum distance between people and
// the robot). Distances are between surfaces and 0 when the solids touch or overlap.

#include "drivers/simcell/shapes.hpp"

namespace cellguard::simcell {

// Shortest distance between segments p0-p1 and q0-q1 (closest points as in Ericson, Real-Time Collision
// Detection, 5.1.9).
double segment_segment_distance(const Vector3& p0, const Vector3& p1, const Vector3& q0,
                                const Vector3& q1) noexcept;

double point_box_distance(const Vector3& point, const BoxShape& box) noexcept;

// Shortest distance between a segment and a box (0 when they intersect).
double segment_box_distance(const Vector3& p0, const Vector3& p1, const BoxShape& box) noexcept;

double capsule_capsule_distance(const CapsuleShape& a, const CapsuleShape& b) noexcept;
double capsule_box_distance(const CapsuleShape& capsule, const BoxShape& box) noexcept;

}  // namespace cellguard::simcell
