#pragma once
// The convex solids of the simulated cell: capsules (people's body parts, the robot's links; a sphere is a
// capsule of zero length), oriented boxes (carried boards, boxes on tables) and convex hulls (tables,
// fixtures). All in the base frame of the robot, SI units.

#include <array>
#include <cstddef>
#include <span>

#include "control/point_filters.hpp"
#include "control/types.hpp"

namespace cellguard::simcell {

using control::Transform;
using control::Vector3;

struct CapsuleShape {
  Vector3 a = Vector3::Zero();
  Vector3 b = Vector3::Zero();
  double radius = 0.0;
};

// A box centred on pose's origin, edges along pose's axes.
struct BoxShape {
  Transform pose = Transform::Identity();  // box frame -> base frame
  Vector3 half_extents = Vector3::Zero();
};

// Intersection of half-spaces n.x + offset <= 0 (n unit, outwards), as control::ConvexPolytope but in
// fixed storage so that a scene can be copied and evaluated without allocating.
inline constexpr std::size_t kMaxHullPlanes = 64;

struct HullShape {
  std::array<Eigen::Vector4d, kMaxHullPlanes> planes{};
  std::size_t plane_count = 0;
};

// Convex hull of a vertex list (brute force over vertex triples: meant for the few corners of a fixture).
// Throws std::invalid_argument when the vertices do not span a volume or need more than kMaxHullPlanes.
HullShape hull_from_vertices(std::span<const Vector3> vertices);

// Copies the half-spaces of a known obstacle. Throws std::invalid_argument when it has too many planes.
HullShape hull_from_polytope(const control::ConvexPolytope& polytope);

// An axis-aligned box as a hull (handy for tests and for tables given by corners).
HullShape hull_from_box(const BoxShape& box);

}  // namespace cellguard::simcell
